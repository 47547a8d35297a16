#include "radiosity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace fovea::render {

namespace {

constexpr char kVersion[] = "fovea-radiosity 1";

struct Hasher {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    }
    template <typename T> void pod(const T& v) { bytes(&v, sizeof v); }
};

struct Patch {
    glm::vec3 centre, n, rho, emit;
    float area;
};

// Slab test: does the open segment p -> q cross the box?
bool segment_hits_box(glm::vec3 p, glm::vec3 d, float len, glm::vec3 lo, glm::vec3 hi) {
    float t0 = 1e-3f, t1 = len - 1e-3f;
    for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-12f) {
            if (p[k] <= lo[k] || p[k] >= hi[k]) return false;
            continue;
        }
        float a = (lo[k] - p[k]) / d[k], b = (hi[k] - p[k]) / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
        if (t0 >= t1) return false;
    }
    return true;
}

glm::vec3 material(const std::vector<glm::vec3>& table, int m) {
    return m >= 0 && m < static_cast<int>(table.size()) ? table[m] : glm::vec3(0);
}

} // namespace

uint64_t radiosity_hash(const RadScene& s, const RadSettings& st) {
    Hasher h;
    h.bytes(kVersion, sizeof kVersion);
    for (const auto& q : s.quads) {
        h.pod(q.a), h.pod(q.b), h.pod(q.c), h.pod(q.d), h.pod(q.n), h.pod(q.material);
    }
    for (const auto& o : s.occluders) h.pod(o.first), h.pod(o.second);
    for (const auto& r : s.reflectance) h.pod(r);
    for (const auto& e : s.emission) h.pod(e);
    h.pod(st.patch_m), h.pod(st.max_shots), h.pod(st.stop_fraction);
    return h.h;
}

RadSolution solve_radiosity(const RadScene& s, const RadSettings& st) {
    const auto t0 = std::chrono::steady_clock::now();
    RadSolution sol;
    sol.hash = radiosity_hash(s, st);
    std::vector<Patch> p;
    for (const auto& q : s.quads) {
        const glm::vec3 u = q.b - q.a, v = q.d - q.a;
        const int nu = std::max(1, static_cast<int>(std::ceil(glm::length(u) / st.patch_m)));
        const int nv = std::max(1, static_cast<int>(std::ceil(glm::length(v) / st.patch_m)));
        sol.nu.push_back(nu);
        sol.nv.push_back(nv);
        const float area = glm::length(glm::cross(u, v)) / static_cast<float>(nu * nv);
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i)
                p.push_back({q.a + u * ((i + 0.5f) / nu) + v * ((j + 0.5f) / nv), q.n, material(s.reflectance, q.material),
                             material(s.emission, q.material), area});
    }
    const size_t n = p.size();
    std::vector<glm::vec3> B(n), unshot(n);
    double emitted = 0;
    for (size_t i = 0; i < n; ++i) {
        B[i] = unshot[i] = p[i].emit;
        emitted += (p[i].emit.r + p[i].emit.g + p[i].emit.b) * p[i].area;
    }
    auto power = [&](size_t i) { return (unshot[i].r + unshot[i].g + unshot[i].b) * p[i].area; };
    double left = emitted;
    while (sol.shots < st.max_shots && emitted > 0) {
        size_t best = 0;
        double bp = -1, total = 0;
        for (size_t i = 0; i < n; ++i) {
            const double w = power(i);
            total += w;
            if (w > bp) bp = w, best = i;
        }
        left = total;
        if (total <= st.stop_fraction * emitted) break;
        const Patch& sh = p[best];
        const glm::vec3 db = unshot[best];
        unshot[best] = glm::vec3(0);
        const glm::vec3 from = sh.centre + sh.n * 1e-3f;
        for (size_t j = 0; j < n; ++j) {
            if (j == best) continue;
            const glm::vec3 d = p[j].centre - sh.centre;
            const float r2 = glm::dot(d, d);
            if (r2 < 1e-10f) continue;
            const float r = std::sqrt(r2);
            const glm::vec3 dir = d / r;
            const float ci = glm::dot(sh.n, dir), cj = -glm::dot(p[j].n, dir);
            if (ci <= 0 || cj <= 0) continue;
            const glm::vec3 to = p[j].centre + p[j].n * 1e-3f, seg = to - from;
            const float len = glm::length(seg);
            bool visible = true;
            for (const auto& [lo, hi] : s.occluders)
                if (segment_hits_box(from, seg / len, len, lo, hi)) {
                    visible = false;
                    break;
                }
            if (!visible) continue;
            // Form factor from receiver j to the shooter (disk of the shooter's area).
            const float fji = ci * cj * sh.area / (3.14159265f * r2 + sh.area);
            const glm::vec3 add = p[j].rho * db * fji;
            B[j] += add;
            unshot[j] += add;
        }
        ++sol.shots;
    }
    // Ambient term (Cohen et al. 1988): the unshot power spread as a uniform
    // interreflected radiosity, rho_avg * unshot_avg / (1 - rho_avg).
    double area = 0;
    glm::dvec3 rho_a(0), un_a(0);
    for (size_t i = 0; i < n; ++i) {
        area += p[i].area;
        rho_a += glm::dvec3(p[i].rho) * static_cast<double>(p[i].area);
        un_a += glm::dvec3(unshot[i]) * static_cast<double>(p[i].area);
    }
    rho_a /= area;
    un_a /= area;
    const glm::vec3 ambient = glm::vec3(un_a / (glm::dvec3(1.0) - rho_a));
    sol.unshot_fraction = emitted > 0 ? left / emitted : 0;
    sol.irradiance.resize(n);
    for (size_t i = 0; i < n; ++i) // irradiance = what arrives: (B - E) / rho, plus the ambient light
        for (int k = 0; k < 3; ++k)
            sol.irradiance[i][k] = (p[i].rho[k] > 1e-4f ? (B[i][k] - p[i].emit[k]) / p[i].rho[k] : 0.0f) + ambient[k];
    sol.patches = static_cast<int>(n);
    sol.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return sol;
}

std::string default_cache_dir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/fovea-view";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/fovea-view";
    return "/tmp/fovea-view-cache";
}

RadSolution cached_radiosity(const RadScene& s, const RadSettings& st, const std::string& dir) {
    const uint64_t hash = radiosity_hash(s, st);
    char name[64];
    std::snprintf(name, sizeof name, "/radiosity-%016llx.bin", static_cast<unsigned long long>(hash));
    const std::string file = dir + name;
    {
        std::ifstream in(file, std::ios::binary);
        RadSolution sol;
        uint64_t h = 0;
        uint32_t quads = 0, patches = 0;
        char magic[8] = {};
        if (in.read(magic, 8) && std::memcmp(magic, "FVRAD001", 8) == 0 && in.read(reinterpret_cast<char*>(&h), 8) &&
            h == hash && in.read(reinterpret_cast<char*>(&quads), 4) && quads == s.quads.size() &&
            in.read(reinterpret_cast<char*>(&patches), 4) && patches < (1u << 24)) {
            sol.nu.resize(quads);
            sol.nv.resize(quads);
            sol.irradiance.resize(patches);
            in.read(reinterpret_cast<char*>(sol.nu.data()), quads * 4);
            in.read(reinterpret_cast<char*>(sol.nv.data()), quads * 4);
            in.read(reinterpret_cast<char*>(&sol.shots), 4);
            in.read(reinterpret_cast<char*>(&sol.unshot_fraction), 8);
            in.read(reinterpret_cast<char*>(sol.irradiance.data()), static_cast<std::streamsize>(patches) * 12);
            size_t expect = 0;
            for (uint32_t q = 0; q < quads; ++q) expect += static_cast<size_t>(sol.nu[q]) * std::max(0, sol.nv[q]);
            if (in && expect == patches) {
                sol.hash = hash;
                sol.patches = static_cast<int>(patches);
                sol.cache_hit = true;
                sol.cache_file = file;
                return sol;
            }
        }
    }
    RadSolution sol = solve_radiosity(s, st);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::string tmp = file + ".tmp" + std::to_string(::getpid());
    std::ofstream out(tmp, std::ios::binary);
    if (out) {
        const uint32_t quads = static_cast<uint32_t>(s.quads.size()), patches = static_cast<uint32_t>(sol.patches);
        out.write("FVRAD001", 8);
        out.write(reinterpret_cast<const char*>(&sol.hash), 8);
        out.write(reinterpret_cast<const char*>(&quads), 4);
        out.write(reinterpret_cast<const char*>(&patches), 4);
        out.write(reinterpret_cast<const char*>(sol.nu.data()), quads * 4);
        out.write(reinterpret_cast<const char*>(sol.nv.data()), quads * 4);
        out.write(reinterpret_cast<const char*>(&sol.shots), 4);
        out.write(reinterpret_cast<const char*>(&sol.unshot_fraction), 8);
        out.write(reinterpret_cast<const char*>(sol.irradiance.data()), static_cast<std::streamsize>(patches) * 12);
        out.close();
        if (out) std::filesystem::rename(tmp, file, ec); // atomic: concurrent runs never read half a file
        if (!out || ec) std::filesystem::remove(tmp, ec);
        else sol.cache_file = file;
    }
    return sol;
}

std::vector<MeshVertex> radiosity_mesh(const RadScene& s, const RadSolution& sol) {
    std::vector<MeshVertex> v;
    size_t base = 0;
    for (size_t qi = 0; qi < s.quads.size(); ++qi) {
        const MeshQuad& q = s.quads[qi];
        const int nu = sol.nu[qi], nv = sol.nv[qi];
        // Corner irradiance: mean of the patches of this quad touching the corner.
        auto node = [&](int i, int j) {
            glm::vec3 sum(0);
            int c = 0;
            for (int dj = -1; dj <= 0; ++dj)
                for (int di = -1; di <= 0; ++di) {
                    const int pi = i + di, pj = j + dj;
                    if (pi < 0 || pj < 0 || pi >= nu || pj >= nv) continue;
                    sum += sol.irradiance[base + static_cast<size_t>(pj) * nu + pi];
                    ++c;
                }
            return sum / static_cast<float>(c);
        };
        const glm::vec3 u = q.b - q.a, w = q.d - q.a;
        auto pos = [&](int i, int j) { return q.a + u * (static_cast<float>(i) / nu) + w * (static_cast<float>(j) / nv); };
        const float m = static_cast<float>(q.material);
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                const MeshVertex a{pos(i, j), q.n, m, node(i, j)}, b{pos(i + 1, j), q.n, m, node(i + 1, j)};
                const MeshVertex c{pos(i + 1, j + 1), q.n, m, node(i + 1, j + 1)}, d{pos(i, j + 1), q.n, m, node(i, j + 1)};
                for (const MeshVertex& x : {a, b, c, a, c, d}) v.push_back(x);
            }
        base += static_cast<size_t>(nu) * nv;
    }
    return v;
}

} // namespace fovea::render

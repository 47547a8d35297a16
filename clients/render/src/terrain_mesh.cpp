#include "terrain_mesh.h"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fovea::render {

glm::vec3 TerrainMesh::surface(int level, double u, double v) const {
    const int nl = n(level);
    u = std::clamp(u, 0.0, static_cast<double>(nl));
    v = std::clamp(v, 0.0, static_cast<double>(nl));
    const int i = std::min(static_cast<int>(std::floor(u)), nl - 1), j = std::min(static_cast<int>(std::floor(v)), nl - 1);
    const float fu = static_cast<float>(u - i), fv = static_cast<float>(v - j);
    const glm::vec3 &p00 = p(level, i, j), &p10 = p(level, i + 1, j), &p01 = p(level, i, j + 1),
                    &p11 = p(level, i + 1, j + 1);
    if (fu >= fv) return p00 + fu * (p10 - p00) + fv * (p11 - p10);
    return p00 + fv * (p01 - p00) + fu * (p11 - p01);
}

namespace {

glm::vec3 grid_normal(const TerrainMesh& m, int level, int i, int j) {
    const int nl = m.n(level);
    const glm::vec3 dx = m.p(level, std::min(i + 1, nl), j) - m.p(level, std::max(i - 1, 0), j);
    const glm::vec3 dz = m.p(level, i, std::min(j + 1, nl)) - m.p(level, i, std::max(j - 1, 0));
    glm::vec3 n = glm::cross(dz, dx);
    if (n.y < 0) n = -n;
    return glm::normalize(n);
}

} // namespace

TerrainMesh build_terrain_mesh(const Dem& dem, int block) {
    if (dem.rows != dem.cols || (dem.rows - 1) % block != 0 || dem.rows - 1 < block)
        throw std::runtime_error("terrain: DEM must be square with (size-1) a multiple of " + std::to_string(block) +
                                 " (got " + std::to_string(dem.rows) + "x" + std::to_string(dem.cols) + ")");
    TerrainMesh m;
    m.n0 = dem.rows - 1;
    m.block = block;
    m.levels = 1;
    while ((block >> m.levels) >= 1) ++m.levels; // block, block/2, ..., 1 quads per block side
    m.blocks_per_side = m.n0 / block;

    // Level 0: geodetic -> ENU on the body's ellipsoid.
    const GeographicLib::Geocentric earth(dem.body.a_m, dem.body.flattening);
    const GeographicLib::LocalCartesian enu(dem.lat((dem.rows - 1) / 2), dem.lon((dem.cols - 1) / 2), 0.0, earth);
    m.pos.resize(static_cast<size_t>(m.levels));
    m.pos[0].resize(static_cast<size_t>(m.n0 + 1) * (m.n0 + 1));
    for (int j = 0; j <= m.n0; ++j)
        for (int i = 0; i <= m.n0; ++i) {
            double e = 0, n = 0, u = 0;
            enu.Forward(dem.lat(j), dem.lon(i), dem.at(j, i), e, n, u);
            m.pos[0][static_cast<size_t>(j) * (m.n0 + 1) + i] = {static_cast<float>(e), static_cast<float>(u),
                                                                 static_cast<float>(-n)};
        }
    // Coarser levels: subsample x/z, average heights with [1 2 1]/4.
    for (int L = 1; L < m.levels; ++L) {
        const int nl = m.n(L), np = m.n(L - 1);
        m.pos[L].resize(static_cast<size_t>(nl + 1) * (nl + 1));
        for (int j = 0; j <= nl; ++j)
            for (int i = 0; i <= nl; ++i) {
                float h = 0, wsum = 0;
                for (int dj = -1; dj <= 1; ++dj)
                    for (int di = -1; di <= 1; ++di) {
                        const int pi = 2 * i + di, pj = 2 * j + dj;
                        if (pi < 0 || pj < 0 || pi > np || pj > np) continue;
                        const float w = (di ? 1.0f : 2.0f) * (dj ? 1.0f : 2.0f);
                        h += w * m.p(L - 1, pi, pj).y;
                        wsum += w;
                    }
                glm::vec3 q = m.p(L - 1, 2 * i, 2 * j);
                q.y = h / wsum;
                m.pos[L][static_cast<size_t>(j) * (nl + 1) + i] = q;
            }
    }
    // Vertices with morph targets.
    m.vertices.resize(static_cast<size_t>(m.levels));
    for (int L = 0; L < m.levels; ++L) {
        const int nl = m.n(L);
        auto& vs = m.vertices[L];
        vs.resize(static_cast<size_t>(nl + 1) * (nl + 1));
        for (int j = 0; j <= nl; ++j)
            for (int i = 0; i <= nl; ++i) {
                TerrainVertex v;
                v.pos = m.p(L, i, j);
                v.normal = grid_normal(m, L, i, j);
                if (L + 1 < m.levels) {
                    v.morph = m.surface(L + 1, i / 2.0, j / 2.0);
                    const glm::vec3 a = grid_normal(m, L + 1, i / 2, j / 2);
                    const glm::vec3 b = grid_normal(m, L + 1, std::min((i + 1) / 2, m.n(L + 1)), std::min((j + 1) / 2, m.n(L + 1)));
                    v.morph_normal = glm::normalize(a + b);
                } else {
                    v.morph = v.pos;
                    v.morph_normal = v.normal;
                }
                v.ij = {static_cast<float>(i << L), static_cast<float>(j << L)};
                vs[static_cast<size_t>(j) * (nl + 1) + i] = v;
            }
    }
    // Geometric error of each level against level 0 at every level-0 node.
    // A node on a block edge counts for every block that contains it.
    m.level_error_m.assign(static_cast<size_t>(m.levels), 0.0f);
    m.block_error_m.assign(static_cast<size_t>(m.blocks_per_side) * m.blocks_per_side,
                           std::vector<float>(static_cast<size_t>(m.levels), 0.0f));
    for (int L = 1; L < m.levels; ++L) {
        const double s = 1.0 / (1 << L);
        for (int j = 0; j <= m.n0; ++j)
            for (int i = 0; i <= m.n0; ++i) {
                const float e = glm::length(m.surface(L, i * s, j * s) - m.p(0, i, j));
                m.level_error_m[L] = std::max(m.level_error_m[L], e);
                for (int by = std::max(0, (j - 1) / block); by <= std::min(j / block, m.blocks_per_side - 1); ++by)
                    for (int bx = std::max(0, (i - 1) / block); bx <= std::min(i / block, m.blocks_per_side - 1); ++bx)
                        if (i >= bx * block && i <= (bx + 1) * block && j >= by * block && j <= (by + 1) * block) {
                            float& be = m.block_error_m[m.block_index(bx, by)][L];
                            be = std::max(be, e);
                        }
            }
    }
    // Block bounds over every level (morphing stays inside them).
    m.block_bounds.resize(static_cast<size_t>(m.blocks_per_side) * m.blocks_per_side);
    for (int by = 0; by < m.blocks_per_side; ++by)
        for (int bx = 0; bx < m.blocks_per_side; ++bx) {
            glm::vec3 lo(1e30f), hi(-1e30f);
            for (int L = 0; L < m.levels; ++L) {
                const int b = block >> L;
                for (int j = by * b; j <= (by + 1) * b; ++j)
                    for (int i = bx * b; i <= (bx + 1) * b; ++i) {
                        lo = glm::min(lo, m.p(L, i, j));
                        hi = glm::max(hi, m.p(L, i, j));
                    }
            }
            m.block_bounds[m.block_index(bx, by)] = {lo, hi};
        }
    return m;
}

} // namespace fovea::render

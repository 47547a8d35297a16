#include "dem.h"

#include <cmath>
#include <tuple>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace fovea::render {

Ellipsoid body_ellipsoid(const std::string& body) {
    if (body == "mars") return {"mars", 3396190.0, (3396190.0 - 3376200.0) / 3396190.0};
    if (body == "earth") return {"earth", 6378137.0, 1.0 / 298.257223563};
    if (body == "moon") return {"moon", 1737400.0, 0.0};
    throw std::runtime_error("unknown body '" + body + "' (mars, earth, moon)");
}

namespace {

// Token reader that knows the line of every token.
class Tokens {
public:
    Tokens(const std::string& text, std::string name) : in_(text), name_(std::move(name)) {}
    bool next(std::string& tok) {
        for (;;) {
            if (ls_ >> tok) return true;
            std::string line;
            if (!std::getline(in_, line)) return false;
            ++line_;
            if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
            ls_.clear();
            ls_.str(line);
        }
    }
    std::string word(const char* what) {
        std::string t;
        if (!next(t)) fail(std::string("unexpected end of file, expected ") + what);
        return t;
    }
    double number(const char* what) {
        const std::string t = word(what);
        size_t used = 0;
        double v = 0;
        try {
            v = std::stod(t, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != t.size() || !std::isfinite(v)) fail(std::string("bad ") + what + ": '" + t + "'");
        return v;
    }
    void expect(const char* key) {
        const std::string t = word(key);
        if (t != key) fail(std::string("expected '") + key + "', got '" + t + "'");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error(name_ + ":" + std::to_string(line_) + ": " + what);
    }

private:
    std::istringstream in_;
    std::istringstream ls_;
    std::string name_;
    size_t line_ = 0;
};

} // namespace

Dem parse_dem(const std::string& text, const std::string& name) {
    Tokens t(text, name);
    Dem d;
    t.expect("fovea-dem");
    if (t.number("version") != 1) t.fail("unsupported fovea-dem version (expected 1)");
    const std::string kind = t.word("body or ellipsoid");
    if (kind == "body") {
        try {
            d.body = body_ellipsoid(t.word("body name"));
        } catch (const std::runtime_error& e) {
            t.fail(e.what());
        }
    } else if (kind == "ellipsoid") {
        d.body.name = "custom";
        d.body.a_m = t.number("equatorial radius");
        d.body.flattening = t.number("flattening");
        if (d.body.a_m < 1e3 || d.body.a_m > 1e8 || d.body.flattening < 0 || d.body.flattening >= 0.5)
            t.fail("ellipsoid out of range (a in [1 km, 1e5 km], 0 <= f < 0.5)");
    } else {
        t.fail("expected 'body' or 'ellipsoid', got '" + kind + "'");
    }
    t.expect("origin");
    d.lat0_deg = t.number("origin latitude");
    d.lon0_deg = t.number("origin longitude");
    t.expect("spacing");
    d.dlat_deg = t.number("latitude spacing");
    d.dlon_deg = t.number("longitude spacing");
    if (!(d.dlat_deg > 0 && d.dlon_deg > 0 && d.dlat_deg < 10 && d.dlon_deg < 10)) t.fail("spacing must be in (0, 10) degrees");
    t.expect("size");
    const double rows = t.number("rows"), cols = t.number("cols");
    if (rows != std::floor(rows) || cols != std::floor(cols) || rows < 2 || cols < 2 || rows > 4097 || cols > 4097)
        t.fail("size must be two integers in 2..4097");
    d.rows = static_cast<int>(rows);
    d.cols = static_cast<int>(cols);
    if (d.lat0_deg < -90 || d.lat(d.rows - 1) > 90) t.fail("latitudes leave [-90, 90]");
    d.height_m.reserve(static_cast<size_t>(d.rows) * d.cols);
    for (size_t i = 0; i < static_cast<size_t>(d.rows) * d.cols; ++i) {
        const double h = t.number("height");
        if (std::abs(h) > 1e5) t.fail("height beyond +-100 km");
        d.height_m.push_back(static_cast<float>(h));
    }
    std::string extra;
    if (t.next(extra)) t.fail("more heights than rows*cols");
    return d;
}

Dem load_dem(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("cannot open DEM " + path);
    f.seekg(0, std::ios::end);
    const auto size = f.tellg();
    if (size > 512LL * 1024 * 1024) throw std::runtime_error("DEM " + path + " is larger than 512 MiB");
    f.seekg(0);
    std::string text(static_cast<size_t>(size), '\0');
    f.read(text.data(), size);
    return parse_dem(text, path);
}

std::string format_dem(const Dem& d) {
    std::ostringstream o;
    o << "fovea-dem 1\n";
    if (d.body.name == "custom")
        o << "ellipsoid " << std::setprecision(12) << d.body.a_m << " " << d.body.flattening << "\n";
    else
        o << "body " << d.body.name << "\n";
    o << std::setprecision(12) << "origin " << d.lat0_deg << " " << d.lon0_deg << "\n"
      << "spacing " << d.dlat_deg << " " << d.dlon_deg << "\n"
      << "size " << d.rows << " " << d.cols << "\n";
    o << std::setprecision(6);
    for (int r = 0; r < d.rows; ++r) {
        for (int c = 0; c < d.cols; ++c) o << d.at(r, c) << (c + 1 < d.cols ? ' ' : '\n');
    }
    return o.str();
}

namespace {

double hash2(int x, int y, uint32_t seed) {
    uint32_t h = static_cast<uint32_t>(x) * 374761393u + static_cast<uint32_t>(y) * 668265263u + seed * 2246822519u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return ((h ^ (h >> 16)) & 0xffffff) / 16777216.0;
}

double value_noise(double x, double y, uint32_t seed) {
    const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
    const double fx = x - xi, fy = y - yi;
    const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
    const double a = hash2(xi, yi, seed), b = hash2(xi + 1, yi, seed);
    const double c = hash2(xi, yi + 1, seed), d = hash2(xi + 1, yi + 1, seed);
    return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

} // namespace

Dem synthetic_mars_tile(int size) {
    Dem d;
    d.body = body_ellipsoid("mars");
    d.rows = d.cols = size;
    const double spacing_m = 10.0;
    const double m_per_deg_lat = d.body.a_m * 3.14159265358979323846 / 180.0;
    d.lat0_deg = 19.1;
    d.lon0_deg = 326.8;
    d.dlat_deg = spacing_m / m_per_deg_lat;
    d.dlon_deg = d.dlat_deg / std::cos(d.lat0_deg * 3.14159265358979323846 / 180.0);
    d.height_m.resize(static_cast<size_t>(size) * size);
    struct Crater {
        double x, y, r;
    };
    std::vector<Crater> craters;
    for (int i = 0; i < 24; ++i)
        craters.push_back({hash2(i, 1, 7) * size * spacing_m, hash2(i, 2, 7) * size * spacing_m,
                           30 + 300 * std::pow(hash2(i, 3, 7), 2.0)});
    // A few large, smooth (eroded) craters along the scripted flight (rows
    // 20-42 % of the tile; the flight looks north from 8 %), so relief is in view.
    const std::tuple<double, double, double> eroded[] = {{0.50, 0.20, 160.0}, {0.41, 0.29, 230.0}, {0.60, 0.35, 120.0},
                                                         {0.47, 0.42, 260.0}};
    for (int r = 0; r < size; ++r)
        for (int c = 0; c < size; ++c) {
            const double x = c * spacing_m, y = r * spacing_m;
            double h = 0, amp = 220, wl = 2400;
            for (int o = 0; o < 7; ++o) { // fBm: broad plains to small bumps
                h += amp * (value_noise(x / wl, y / wl, 11u + o) - 0.5);
                amp *= 0.45;
                wl *= 0.5;
            }
            for (const auto& [fx, fy, rr] : eroded) { // smooth bowl and rim: no slope break
                if (size < 513) break; // only the default tile flown by the scene (the LOD tests use 257)
                const double q = std::hypot(x - fx * size * spacing_m, y - fy * size * spacing_m) / rr;
                if (q < 1.0) h -= rr * 0.22 * (1 - q * q) * (1 - q * q);
                h += rr * 0.05 * std::exp(-(q - 1.0) * (q - 1.0) / 0.08);
            }
            for (const auto& k : craters) { // bowl with a raised rim
                const double q = std::hypot(x - k.x, y - k.y) / k.r;
                if (q < 1.0) h += k.r * 0.25 * (q * q - 1.0);
                else if (q < 1.6) h += k.r * 0.06 * std::pow(std::cos((q - 1.0) / 0.6 * 1.5707963), 2.0);
            }
            d.height_m[static_cast<size_t>(r) * size + c] = static_cast<float>(h - 3000.0); // below datum, like Ares Vallis
        }
    return d;
}

} // namespace fovea::render

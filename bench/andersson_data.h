// Loader for recordings in the layout of ../shared/data/andersson2017
// (TSV: t_s, x_px, y_px, label_MN, label_RA after two '#' lines; the first
// names fs, screen px, screen m and viewing distance). The data is GPL-3.0:
// read at bench/test time from ../shared, never copied into the repository.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "foundation/geometry.h"

namespace fovea::bench {

struct Recording {
    std::string name, stimulus; // stimulus: img, dots or video (the folder)
    double fs = 500;
    ViewGeometry geo;
    std::vector<double> t, x, y;
    std::vector<uint8_t> mn, ra;
};

inline Recording load_recording(const std::filesystem::path& path) {
    Recording r;
    r.name = path.stem().string();
    r.stimulus = path.parent_path().filename().string();
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path.string() + ": cannot open");
    std::string line;
    int lineno = 0;
    bool geo = false;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty()) continue;
        if (line[0] == '#') {
            const char* fs = std::strstr(line.c_str(), "fs=");
            const char* sc = std::strstr(line.c_str(), "screen ");
            const char* vd = std::strstr(line.c_str(), "viewing distance ");
            if (fs && sc && vd) {
                double w, h, wm, hm;
                r.fs = std::atof(fs + 3);
                if (std::sscanf(sc, "screen %lfx%lf px, %lfx%lf m", &w, &h, &wm, &hm) != 4)
                    throw std::runtime_error(path.string() + ":" + std::to_string(lineno) + ": bad screen geometry");
                r.geo = {w, h, wm, hm, std::atof(vd + 17)};
                geo = true;
            }
            continue;
        }
        if (line.rfind("t_s", 0) == 0) continue;
        double t, x, y;
        int a, b;
        char xs[32], ys[32];
        if (std::sscanf(line.c_str(), "%lf %31s %31s %d %d", &t, xs, ys, &a, &b) != 5)
            throw std::runtime_error(path.string() + ":" + std::to_string(lineno) + ": expected 5 columns");
        x = std::strtod(xs, nullptr); // "nan" parses to NaN
        y = std::strtod(ys, nullptr);
        r.t.push_back(t);
        r.x.push_back(x);
        r.y.push_back(y);
        r.mn.push_back(uint8_t(std::clamp(a, 0, 9)));
        r.ra.push_back(uint8_t(std::clamp(b, 0, 9)));
        if (r.t.size() > 50'000'000) throw std::runtime_error(path.string() + ": too many rows");
    }
    if (!geo) throw std::runtime_error(path.string() + ": no geometry header (fs=, screen, viewing distance)");
    if (!(r.fs > 1 && r.fs < 1e5 && r.geo.distance_m > 0 && r.geo.width_m > 0 && r.geo.width_px > 0))
        throw std::runtime_error(path.string() + ": geometry out of range");
    return r;
}

inline std::vector<Recording> load_dir(const std::filesystem::path& dir) {
    std::vector<Recording> out;
    std::vector<std::filesystem::path> files;
    for (const char* sub : {"img", "dots", "video"}) {
        const auto d = dir / sub;
        if (!std::filesystem::is_directory(d)) continue;
        for (auto& e : std::filesystem::directory_iterator(d))
            if (e.path().extension() == ".tsv") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (auto& f : files) out.push_back(load_recording(f));
    return out;
}

// Cohen's kappa of one class against the rest, pooled as Andersson et al.
// (2017): the algorithm's labels, twice, against MN's then RA's labels.
struct KappaCounts {
    double n = 0, a = 0, b = 0, ab = 0; // total, alg positive, human positive, both
    void add(bool alg, bool human) {
        n += 1;
        a += alg;
        b += human;
        ab += alg && human;
    }
    double kappa() const {
        if (n == 0) return NAN;
        const double po = (n - a - b + 2 * ab) / n;
        const double pe = (a / n) * (b / n) + (1 - a / n) * (1 - b / n);
        if (a == 0 || b == 0) return 0.0; // class never labelled by one side: no agreement (Andersson's dash)
        return (po - pe) / (1 - pe);
    }
};

} // namespace fovea::bench

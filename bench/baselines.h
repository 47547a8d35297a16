// Offline baseline detectors for the events bench (Salvucci & Goldberg 2000),
// with the parameters Andersson et al. (2017) used: I-VT 45.36 deg/s, I-DT
// dispersion 2.7 deg and minimum fixation 55 ms. Labels use EyeClass codes;
// I-VT/I-DT know only fixation and saccade (everything not fixation is a
// saccade for I-DT), and signal loss is None.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "event_detector.h"
#include "foundation/geometry.h"

namespace fovea::bench {

inline std::vector<uint8_t> ivt(const std::vector<double>& xd, const std::vector<double>& yd, double fs,
                                double thr_dps = 45.36) {
    const size_t n = xd.size();
    std::vector<uint8_t> out(n, uint8_t(EyeClass::None));
    for (size_t i = 1; i < n; ++i) {
        const double v = std::hypot(xd[i] - xd[i - 1], yd[i] - yd[i - 1]) * fs;
        if (std::isfinite(v)) out[i] = uint8_t(v > thr_dps ? EyeClass::Saccade : EyeClass::Fixation);
    }
    if (n > 1) out[0] = out[1];
    return out;
}

inline std::vector<uint8_t> idt(const std::vector<double>& xd, const std::vector<double>& yd, double fs,
                                double disp_deg = 2.7, double min_dur_s = 0.055) {
    const size_t n = xd.size(), w = std::max<size_t>(2, size_t(std::lround(min_dur_s * fs)));
    std::vector<uint8_t> out(n, uint8_t(EyeClass::Saccade));
    for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(xd[i]) || !std::isfinite(yd[i])) out[i] = uint8_t(EyeClass::None);
    auto disp = [&](size_t a, size_t b, bool& ok) { // [a, b)
        double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
        ok = true;
        for (size_t k = a; k < b; ++k) {
            if (!std::isfinite(xd[k])) { ok = false; return 0.0; }
            x0 = std::min(x0, xd[k]); x1 = std::max(x1, xd[k]);
            y0 = std::min(y0, yd[k]); y1 = std::max(y1, yd[k]);
        }
        return (x1 - x0) + (y1 - y0);
    };
    size_t i = 0;
    while (i + w <= n) {
        bool ok;
        if (disp(i, i + w, ok) <= disp_deg && ok) {
            size_t j = i + w;
            while (j < n) { // grow while the dispersion stays under threshold
                bool ok2;
                if (!(disp(i, j + 1, ok2) <= disp_deg && ok2)) break;
                ++j;
            }
            for (size_t k = i; k < j; ++k) out[k] = uint8_t(EyeClass::Fixation);
            i = j;
        } else {
            ++i;
        }
    }
    return out;
}

} // namespace fovea::bench

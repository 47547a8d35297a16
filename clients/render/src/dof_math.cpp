#include "dof_math.h"

#include <algorithm>
#include <cmath>

namespace fovea::render {

double coc_sensor(double a, double f, double d0, double dp) {
    d0 = std::max(d0, f * (1.0 + 1e-3));
    dp = std::max(dp, 1e-4);
    return a * std::abs(f / (d0 - f)) * std::abs(1.0 - d0 / dp);
}

double coc_pixels(const Lens& lens, double d0, double dp, double fovy_rad, int height_px) {
    const double f = lens.focal_m;
    d0 = std::max(d0, f * (1.0 + 1e-3));
    const double v = f * d0 / (d0 - f);
    const double sensor_h = 2.0 * v * std::tan(fovy_rad / 2);
    return coc_sensor(lens.aperture_m, f, d0, dp) / sensor_h * height_px;
}

double coc_pixel_scale(const Lens& lens, double d0, double fovy_rad, int height_px) {
    d0 = std::max(d0, lens.focal_m * (1.0 + 1e-3));
    return lens.aperture_m * height_px / (2.0 * d0 * std::tan(fovy_rad / 2));
}

double FocusFilter::update(double target_m, double dt_s, bool frozen) {
    const double target_d = 1.0 / std::clamp(target_m, min_m_, max_m_);
    if (!init_) {
        diopters_ = target_d;
        init_ = true;
    } else if (!frozen) {
        const double k = tau_s_ > 0 ? 1.0 - std::exp(-std::max(dt_s, 0.0) / tau_s_) : 1.0;
        diopters_ += (target_d - diopters_) * k;
    }
    return focus_m();
}

double robust_focus_depth(float* depths, int n, double fallback_m) {
    if (n <= 0) return fallback_m;
    std::nth_element(depths, depths + n / 2, depths + n);
    return depths[n / 2];
}

} // namespace fovea::render

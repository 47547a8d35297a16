#include "washout.h"

#include <algorithm>
#include <cmath>

namespace fovea {

namespace {
constexpr double kDegPerRad = 180.0 / M_PI;
}

void WashoutFilter::reset() {
    lp_[0] = lp_[1] = {};
    hp_[0] = hp_[1] = {};
    tilt_[0] = tilt_[1] = 0;
    tilt_rate_[0] = tilt_rate_[1] = 0;
}

// Semi-implicit Euler: stable for omega * dt well below 1 (a seat runs at
// >= 50 Hz, omega is a few rad/s).
void WashoutFilter::LowPass2::step(double u, double omega, double zeta, double dt) {
    xd += dt * (omega * omega * (u - x) - 2 * zeta * omega * xd);
    x += dt * xd;
}

void WashoutFilter::HighPassRate::step(double rate, double omega, double zeta, double dt) {
    // x1' = x2, x2' = rate - omega^2 x1 - 2 zeta omega x2; y = x2.
    x2 += dt * (rate - omega * omega * x1 - 2 * zeta * omega * x2);
    x1 += dt * x2;
}

void WashoutFilter::step(const double f[3], const double w[3], double dt) {
    if (!(dt > 0)) return;
    // Tilt coordination: forward force -> nose up, leftward force -> right side down.
    const double force[2] = {f[0] * p_.force_gain, f[1] * p_.force_gain};
    const double lim = p_.tilt_rate_limit_dps, acc = p_.tilt_accel_dps2;
    for (int i = 0; i < 2; ++i) {
        lp_[i].step(force[i], p_.tilt_omega, p_.tilt_zeta, dt);
        const double want = std::clamp(std::atan2(lp_[i].x, p_.g) * kDegPerRad, -p_.tilt_max_deg, p_.tilt_max_deg);
        // Rate toward the wanted tilt along a braking curve, at most the
        // perceptual limit; the rate itself changes by at most acc * dt.
        const double e = want - tilt_[i];
        const double rate = std::copysign(std::min({lim, std::sqrt(2 * acc * std::fabs(e)), std::fabs(e) / dt}), e);
        tilt_rate_[i] += std::clamp(rate - tilt_rate_[i], -acc * dt, acc * dt);
        tilt_[i] += tilt_rate_[i] * dt;
    }
    // Rotation: roll rate is about +x (right side down positive); pitch nose
    // up is about -y.
    const double rate_dps[2] = {-w[1] * kDegPerRad * p_.rate_gain, w[0] * kDegPerRad * p_.rate_gain};
    for (int i = 0; i < 2; ++i) hp_[i].step(rate_dps[i], p_.hp_omega, p_.hp_zeta, dt);
}

} // namespace fovea

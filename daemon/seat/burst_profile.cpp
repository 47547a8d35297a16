#include "burst_profile.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace fovea {

BurstPlan plan_burst(const SeatConfig& cfg, const double from[2], const double to[2], double peak_accel,
                     double duration) {
    BurstPlan b;
    double t_min = 0, t_accel = 0;
    for (int i = 0; i < 2; ++i) {
        const SeatAxisLimit& a = cfg.axis[i];
        const double d = std::fabs(to[i] - from[i]);
        t_min = std::max({t_min, kMinJerkPeakRate * d / a.max_rate, std::sqrt(kMinJerkPeakAccel * d / a.max_accel)});
        if (peak_accel > 0) t_accel = std::max(t_accel, std::sqrt(kMinJerkPeakAccel * d / peak_accel));
    }
    double want = duration > 0 ? duration : peak_accel > 0 ? t_accel : t_min;
    if (want < t_min) {
        b.bounded = true;
        b.note = duration > 0 ? fmt::format("burst lengthened from {:.3g} s to {:.3g} s to stay inside the envelope's "
                                            "rate and acceleration limits",
                                            duration, t_min)
                              : fmt::format("peak acceleration {:g} deg/s^2 exceeds the envelope: burst takes {:.3g} s",
                                            peak_accel, t_min);
        want = t_min;
    }
    if (t_min > kMaxBurstS) {
        b.refused = fmt::format("burst needs {:.3g} s inside the envelope's limits, over the {:g} s a burst may take",
                                t_min, kMaxBurstS); // fits a command reply's 96 bytes
        return b;
    }
    if (want > kMaxBurstS) { // only a tiny peak_accel gets here: a longer duration is refused before
        b.bounded = true;
        b.note = fmt::format("peak acceleration {:.3g} deg/s^2 would take {:.3g} s: burst shortened to {:g} s",
                             peak_accel, want, kMaxBurstS);
        want = kMaxBurstS;
    }
    b.duration_s = std::max(want, 0.02); // at least a few device periods
    return b;
}

void Quintic::plan(double p0, double v0, double a0, double p1, double T) {
    T_ = T;
    const double d = p1 - p0, T2 = T * T, T3 = T2 * T;
    c_[0] = p0;
    c_[1] = v0;
    c_[2] = a0 / 2;
    c_[3] = (20 * d - 12 * v0 * T - 3 * a0 * T2) / (2 * T3);
    c_[4] = (-30 * d + 16 * v0 * T + 3 * a0 * T2) / (2 * T3 * T);
    c_[5] = (12 * d - 6 * v0 * T - a0 * T2) / (2 * T3 * T2);
}

void Quintic::eval(double t, double& p, double& v, double& a) const {
    t = std::clamp(t, 0.0, T_);
    const double* c = c_;
    p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    v = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
    a = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
}

bool burst_within(const SeatConfig& cfg, const Quintic q[2]) {
    constexpr int kSamples = 64;
    for (int i = 0; i < 2; ++i) {
        const SeatAxisLimit& a = cfg.axis[i];
        for (int k = 0; k <= kSamples; ++k) {
            double p, v, acc;
            q[i].eval(q[i].duration() * k / kSamples, p, v, acc);
            // 1% slack: the samples bracket the true extremes.
            if (p < a.min - 1e-6 || p > a.max + 1e-6 || std::fabs(v) > a.max_rate * 1.01 ||
                std::fabs(acc) > a.max_accel * 1.01)
                return false;
        }
    }
    return true;
}

} // namespace fovea

// The washout filter against known truth: sustained acceleration becomes the
// tilt atan(a/g) reached no faster than the tilt-rate limit; a rotation step
// is high-passed back to neutral.
#include <gtest/gtest.h>

#include <cmath>

#include "seat/washout.h"

using namespace fovea;

namespace {
constexpr double kDt = 1.0 / 250, kDegPerRad = 180 / M_PI;
}

TEST(SeatWashout, SteadyAccelerationTiltsToAtanAOverGAtTheRateLimit) {
    WashoutParams p;
    WashoutFilter w(p);
    const double a = 2.0; // m/s^2 forward, and 1 m/s^2 to the left
    const double f[3] = {a, 1.0, p.g}, omega[3] = {0, 0, 0};
    double prev_pitch = 0, max_rate = 0;
    for (int k = 0; k < 30 * 250; ++k) {
        w.step(f, omega, kDt);
        max_rate = std::max(max_rate, std::fabs(w.pitch_deg() - prev_pitch) / kDt);
        prev_pitch = w.pitch_deg();
    }
    EXPECT_NEAR(w.pitch_deg(), std::atan(a / p.g) * kDegPerRad, 0.01);   // 11.53 deg, nose up
    EXPECT_NEAR(w.roll_deg(), std::atan(1.0 / p.g) * kDegPerRad, 0.01);  // right side down
    EXPECT_LE(max_rate, p.tilt_rate_limit_dps + 1e-9);
    EXPECT_GT(max_rate, p.tilt_rate_limit_dps * 0.95); // the limit is what paced it
    // 11.53 deg at 3 deg/s takes at least 3.8 s.
    WashoutFilter t(p);
    int ticks = 0;
    while (t.pitch_deg() < std::atan(a / p.g) * kDegPerRad - 0.05) t.step(f, omega, kDt), ++ticks;
    EXPECT_GE(ticks * kDt, std::atan(a / p.g) * kDegPerRad / p.tilt_rate_limit_dps);
}

TEST(SeatWashout, SustainedRotationIsWashedBackToNeutral) {
    WashoutFilter w;
    const double f[3] = {0, 0, 9.80665};
    const double roll_rate[3] = {10 / kDegPerRad, 0, 0}; // 10 deg/s about x, held
    double peak = 0;
    for (int k = 0; k < 20 * 250; ++k) {
        w.step(f, roll_rate, kDt);
        peak = std::max(peak, w.roll_deg());
    }
    EXPECT_GT(peak, 2.0);                   // the onset is felt (right side down)...
    EXPECT_NEAR(w.roll_deg(), 0, 0.01);     // ...and washed out
    EXPECT_NEAR(w.pitch_deg(), 0, 1e-9);
    // An attitude step (a rate pulse) returns to neutral as well.
    WashoutFilter s;
    const double pitch_up[3] = {0, -10 / kDegPerRad, 0}; // nose up is about -y
    for (int k = 0; k < 250; ++k) s.step(f, pitch_up, kDt); // 10 deg in 1 s
    const double zero[3] = {0, 0, 0};
    EXPECT_GT(s.pitch_deg(), 1.0);
    for (int k = 0; k < 20 * 250; ++k) s.step(f, zero, kDt);
    EXPECT_NEAR(s.pitch_deg(), 0, 0.01);
}

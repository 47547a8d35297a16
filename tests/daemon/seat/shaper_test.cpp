// The shaper against its own envelope: every setpoint inside the limits,
// whatever the intents; bursts arrive when planned along a smooth profile.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fovea_command.h"
#include "seat/burst_profile.h"
#include "seat/seat_shaper.h"
#include "seat_test_util.h"

using namespace fovea;
using fovea::test::seat_config;

namespace {

constexpr double kDt = 1.0 / 250;

// Steps the shaper, checking position, rate and acceleration every tick.
struct Watch {
    SeatShaper& s;
    const SeatConfig& c;
    double prev_v[2] = {0, 0};
    double max_a[2] = {0, 0}, max_v[2] = {0, 0};
    void run(double seconds) {
        for (int k = 0; k < int(std::lround(seconds / kDt)); ++k) {
            s.step(kDt);
            for (int i = 0; i < 2; ++i) {
                const SeatAxisLimit& a = c.axis[i];
                ASSERT_GE(s.pos(i), a.min);
                ASSERT_LE(s.pos(i), a.max);
                ASSERT_LE(std::fabs(s.vel(i)), a.max_rate + 1e-9);
                const double acc = (s.vel(i) - prev_v[i]) / kDt;
                ASSERT_LE(std::fabs(acc), a.max_accel * 1.02 + 1e-6) << "axis " << i << " tick " << k;
                max_a[i] = std::max(max_a[i], std::fabs(acc));
                max_v[i] = std::max(max_v[i], std::fabs(s.vel(i)));
                prev_v[i] = s.vel(i);
            }
        }
    }
};

SeatIntent target(double p, double r, uint64_t seq = 1) {
    SeatIntent in;
    in.kind = SeatIntent::Target;
    in.v[0] = p, in.v[1] = r;
    in.seq = seq;
    return in;
}

} // namespace

TEST(SeatShaper, StepTargetIsReachedInsideRateAndAccelerationLimits) {
    SeatConfig c = seat_config("pitch_max_deg = 30\npitch_rate_dps = 20\npitch_accel_dps2 = 40\n");
    SeatShaper s(c);
    Watch w{s, c};
    s.apply(target(25, -10, 7));
    w.run(3.0);
    EXPECT_NEAR(s.pos(0), 25, 1e-3);
    EXPECT_NEAR(s.pos(1), -10, 1e-3);
    EXPECT_NEAR(w.max_v[0], 20, 0.5); // cruises at the rate limit
    EXPECT_GT(w.max_a[0], 30);         // and uses the acceleration it has
    EXPECT_EQ(s.seq(), 7u);
    // Trapezoid time for 25 deg at 20 deg/s and 40 deg/s^2: 25/20 + 20/40 = 1.75 s.
    SeatShaper t(c);
    t.apply(target(25, 0));
    int ticks = 0;
    while (std::fabs(t.pos(0) - 25) > 0.01 && ticks < 2000) t.step(kDt), ++ticks;
    EXPECT_NEAR(ticks * kDt, 1.75, 0.08);
}

TEST(SeatShaper, RapidlyAlternatingTargetsStayInsideTheEnvelope) {
    SeatConfig c = seat_config("pitch_max_deg = 20\nroll_max_deg = 20\n");
    SeatShaper s(c);
    Watch w{s, c};
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-20, 20);
    for (int k = 0; k < 500; ++k) {
        const double sign = (k & 1) ? 1 : -1;
        s.apply(target(sign * 20, u(rng), uint64_t(k + 1))); // full-scale flip every tick
        w.run(kDt);
    }
    for (int k = 0; k < 300; ++k) { // and every few ticks
        if (k % 3 == 0) s.apply(target(u(rng), u(rng)));
        w.run(kDt);
    }
}

TEST(SeatShaper, StopDeceleratesThenHolds) {
    SeatConfig c = seat_config("pitch_max_deg = 40\n");
    SeatShaper s(c);
    Watch w{s, c};
    s.apply(target(40, 0));
    w.run(0.8);
    ASSERT_GT(std::fabs(s.vel(0)), 10);
    SeatIntent stop;
    stop.kind = SeatIntent::Stop;
    s.apply(stop);
    w.run(1.0);
    const double held = s.pos(0);
    EXPECT_EQ(s.vel(0), 0);
    w.run(0.5);
    EXPECT_EQ(s.pos(0), held);
    EXPECT_LT(held, 40);
}

TEST(SeatShaper, NeutralReturnIsShapedToo) {
    SeatConfig c = seat_config("pitch_max_deg = 30\nroll_max_deg = 30\n");
    SeatShaper s(c);
    s.reset(28, -25); // e.g. the measured attitude after a reconnect
    Watch w{s, c};
    SeatIntent n;
    n.kind = SeatIntent::Neutral;
    s.apply(n);
    w.run(4.0);
    EXPECT_TRUE(s.at_neutral());
}

TEST(SeatShaper, BurstArrivesOnTimeAlongAMinimumJerkProfile) {
    SeatConfig c = seat_config("pitch_max_deg = 30\npitch_rate_dps = 60\npitch_accel_dps2 = 200\n");
    const double from[2] = {0, 0}, to[2] = {15, 0};
    BurstPlan plan = plan_burst(c, from, to, 0, 1.0);
    ASSERT_FALSE(plan.bounded);
    ASSERT_DOUBLE_EQ(plan.duration_s, 1.0);
    SeatShaper s(c);
    SeatIntent b;
    b.kind = SeatIntent::Burst;
    b.v[0] = 15;
    b.duration_s = plan.duration_s;
    s.apply(b);
    ASSERT_EQ(s.mode(), SeatShaper::Mode::Burst);
    Watch w{s, c};
    w.run(0.5);
    EXPECT_NEAR(s.pos(0), 7.5, 0.05);             // symmetric profile: half way at half time
    EXPECT_NEAR(s.vel(0), 1.875 * 15, 0.05);      // its peak rate, 1.875 d/T
    w.run(0.52);
    EXPECT_NEAR(s.pos(0), 15, 1e-6);
    EXPECT_NEAR(w.max_a[0], 5.7735 * 15, 1.0);    // peak acceleration 5.77 d/T^2
    EXPECT_EQ(s.mode(), SeatShaper::Mode::Track); // and then holds there
}

// Before: peak_accel 1e-12 planned a burst of about 10^6 s, past the 60 s
// that a burst's duration may be. Now it is shortened to 60 s and says so;
// an envelope too slow to get there within 60 s refuses the burst.
TEST(SeatShaper, BurstNeverTakesLongerThanTheLimit) {
    SeatConfig c = seat_config("pitch_max_deg = 30\npitch_rate_dps = 20\npitch_accel_dps2 = 40\n");
    const double from[2] = {0, 0}, to[2] = {5, 0};
    BurstPlan gentle = plan_burst(c, from, to, 1e-12, 0);
    EXPECT_TRUE(gentle.refused.empty()) << gentle.refused;
    EXPECT_TRUE(gentle.bounded);
    EXPECT_DOUBLE_EQ(gentle.duration_s, kMaxBurstS);
    EXPECT_NE(gentle.note.find("burst shortened to 60 s"), std::string::npos) << gentle.note;
    EXPECT_LT(gentle.note.size(), sizeof(fovea_command_reply{}.reason)) << "fits a command reply";
    // 0.1 deg/s over 60 deg: 1.875 * 60 / 0.1 = 1125 s at the least.
    SeatConfig slow = seat_config("pitch_max_deg = 30\npitch_rate_dps = 0.1\n");
    const double far_from[2] = {-30, 0}, far_to[2] = {30, 0};
    BurstPlan none = plan_burst(slow, far_from, far_to, 0, 0);
    EXPECT_NE(none.refused.find("burst needs 1.12e+03 s inside the envelope's limits, over the 60 s"),
              std::string::npos) << none.refused;
    EXPECT_LT(none.refused.size(), sizeof(fovea_command_reply{}.reason));
}

TEST(SeatShaper, BurstFasterThanTheEnvelopeIsLengthened) {
    SeatConfig c = seat_config("pitch_max_deg = 30\npitch_rate_dps = 20\npitch_accel_dps2 = 40\n");
    const double from[2] = {0, 0}, to[2] = {20, 0};
    BurstPlan plan = plan_burst(c, from, to, 0, 0.2);
    EXPECT_TRUE(plan.bounded);
    EXPECT_NEAR(plan.duration_s, 1.875 * 20 / 20, 1e-9); // the rate bound: 1.875 s
    EXPECT_NE(plan.note.find("lengthened"), std::string::npos) << plan.note;
    BurstPlan accel = plan_burst(c, from, to, 1000, 0);
    EXPECT_TRUE(accel.bounded);
    // A burst from a moving seat is re-planned from its real state and still fits.
    SeatShaper s(c);
    Watch w{s, c};
    s.apply(target(-30, 0));
    w.run(0.6);
    SeatIntent b;
    b.kind = SeatIntent::Burst;
    b.v[0] = 20;
    b.duration_s = plan.duration_s;
    s.apply(b);
    w.run(6.0);
    EXPECT_NEAR(s.pos(0), 20, 1e-3);
}

TEST(SeatShaper, CueTargetsAreFollowedAtTheTiltRateWithoutOvershoot) {
    SeatConfig c = seat_config("pitch_max_deg = 30\n");
    SeatShaper s(c);
    Watch w{s, c};
    SeatIntent cue;
    cue.kind = SeatIntent::Cue;
    cue.v[0] = 3.0, cue.v[2] = 9.80665; // steady forward acceleration
    s.apply(cue);
    double max_rate = 0;
    for (int k = 0; k < 8 * 250; ++k) {
        w.run(kDt);
        max_rate = std::max(max_rate, s.vel(0));
    }
    EXPECT_NEAR(s.pos(0), std::atan(3.0 / 9.80665) * 180 / M_PI, 0.01); // 16.99 deg, reached
    EXPECT_LE(max_rate, c.washout.tilt_rate_limit_dps + 1e-6);         // never above the tilt-rate limit
    cue.v[0] = -3.0; // the reversal: no rate overshoot either
    s.apply(cue);
    double min_rate = 0;
    for (int k = 0; k < 15 * 250; ++k) {
        w.run(kDt);
        min_rate = std::min(min_rate, s.vel(0));
    }
    EXPECT_GE(min_rate, -c.washout.tilt_rate_limit_dps - 1e-6);
    EXPECT_NEAR(s.pos(0), -std::atan(3.0 / 9.80665) * 180 / M_PI, 0.01);
}

// The emulators' pneumatic seat model (pure, deterministic): each property
// the emulator promises, from known dynamics.
#include <gtest/gtest.h>

#include <cmath>

#include "fovea_seat.h"
#include "seat_model.h"

using namespace fovea::sim;

namespace {
// Runs the model for s seconds in 1 ms steps; returns the peak |rate| seen.
double run(SeatModel& m, double s) {
    double peak = 0;
    for (int i = 0; i < int(s * 1000); ++i) {
        m.step(0.001);
        peak = std::max(peak, std::fabs(m.state().vel[0]));
    }
    return peak;
}
} // namespace

TEST(SeatModel, FirstOrderLagReachesTheTargetToTheDeadbandAndSaturatesTheRate) {
    SeatModelParams p;
    p.tau_s = 0.1, p.max_rate_dps = 60, p.deadband_deg = 0.1;
    SeatModel m(p);
    m.set_target(3, 0); // small step: no saturation, e^-1 after one tau
    run(m, 0.1);
    EXPECT_NEAR(m.state().pos[0], 3 * (1 - std::exp(-1.0)), 0.05);
    run(m, 1.0);
    EXPECT_LT(std::fabs(m.state().pos[0] - 3), 0.1 + 1e-9); // stops inside the deadband
    EXPECT_GT(std::fabs(m.state().pos[0] - 3), 0.05);       // ... at its edge, not on the target
    SeatModel big(p);
    big.set_target(40, 0);
    const double peak = run(big, 0.3);
    EXPECT_NEAR(peak, 60, 1e-9);                              // rate-limited
    EXPECT_NEAR(big.state().pos[0], 0.3 * 60, 0.5);
}

TEST(SeatModel, LowSupplyPressureLimitsRateAndReach) {
    SeatModelParams p;
    p.supply_bar = 3, p.full_supply_bar = 6, p.range_deg = 60, p.max_rate_dps = 60;
    SeatModel m(p);
    m.set_target(50, 0);
    EXPECT_NEAR(run(m, 0.2), 30, 1e-9); // half the pressure, half the rate
    run(m, 3);
    EXPECT_NEAR(m.state().pos[0], 30, 0.11); // and half the range
}

TEST(SeatModel, OvershootIsTheConfiguredFraction) {
    SeatModelParams p;
    p.overshoot = 0.2, p.tau_s = 0.05, p.max_rate_dps = 1000, p.deadband_deg = 0;
    SeatModel m(p);
    m.set_target(10, 0);
    double peak = 0;
    for (int i = 0; i < 2000; ++i) {
        m.step(0.0005);
        peak = std::max(peak, m.state().pos[0]);
    }
    EXPECT_NEAR(peak, 12, 0.15);
    EXPECT_NEAR(m.state().pos[0], 10, 0.1);
}

TEST(SeatModel, LimitSwitchEstopFaultStallAndWatchdog) {
    SeatModelParams p;
    p.limit_switch_deg = 20;
    SeatModel m(p);
    m.set_target(30, 0);
    run(m, 2);
    EXPECT_DOUBLE_EQ(m.state().pos[0], 20);
    EXPECT_TRUE(m.state().flags() & FOVEA_SEAT_LIMIT);

    SeatModel s(SeatModelParams{});
    s.set_target(10, 10);
    run(s, 0.1);
    s.stall(true);
    const double at = s.state().pos[0];
    run(s, 0.5);
    EXPECT_DOUBLE_EQ(s.state().pos[0], at); // stuck
    s.stall(false);
    s.fault(0x42);
    run(s, 0.5);
    EXPECT_DOUBLE_EQ(s.state().pos[0], at); // a faulted drive holds
    EXPECT_TRUE(s.state().flags() & FOVEA_SEAT_FAULT);
    EXPECT_FALSE(s.state().flags() & FOVEA_SEAT_ENABLED);
    s.set_target(-20, 0);
    EXPECT_DOUBLE_EQ(s.state().target[0], 10); // ignored while faulted
    s.fault(0);
    s.estop(true);
    run(s, 2);
    EXPECT_LT(std::fabs(s.state().pos[0]), 0.11); // vented to neutral
    EXPECT_TRUE(s.state().flags() & FOVEA_SEAT_ESTOP);
    s.set_target(15, 0);
    EXPECT_DOUBLE_EQ(s.state().target[0], 0);

    SeatModel w(SeatModelParams{});
    w.set_target(25, -5);
    run(w, 1);
    w.watchdog_trip();
    run(w, 2);
    EXPECT_TRUE(w.state().watchdog);
    EXPECT_LT(std::fabs(w.state().pos[0]), 0.11);
    w.set_target(5, 0); // a host again: the watchdog clears
    EXPECT_FALSE(w.state().watchdog);
}

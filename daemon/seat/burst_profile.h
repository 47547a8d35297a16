// A burst: a minimum-jerk (quintic) move from the seat's current state
// (position, rate, acceleration) to a target attitude at rest, in a duration
// chosen so that rate and acceleration stay inside the envelope. Continuous
// acceleration: the "brief bursts of acceleration toward specified
// attitudes" of seed 001, without jerks the occupant would feel as knocks.
#pragma once

#include <string>

#include "seat_config.h"

namespace fovea {

// Rest-to-rest minimum-jerk peaks: rate 1.875 d/T, acceleration 5.7735 d/T^2.
constexpr double kMinJerkPeakRate = 1.875;
constexpr double kMinJerkPeakAccel = 5.773502691896258;

// The longest a burst may take (docs/seat.md): a longer request is refused,
// a tiny peak acceleration shortened to it.
constexpr double kMaxBurstS = 60.0;

// The duration of a rest-to-rest burst over |d| deg on each axis, the
// client's request (peak_accel deg/s^2 and duration s, 0 = unset) bounded by
// the envelope and by kMaxBurstS. note says what was bounded ("" when the
// request fit); refused says why no burst fits (an envelope too slow to get
// there within kMaxBurstS), and then the plan is not to be used.
struct BurstPlan {
    double duration_s = 0;
    bool bounded = false;
    std::string note;
    std::string refused;
};
BurstPlan plan_burst(const SeatConfig& cfg, const double from[2], const double to[2], double peak_accel,
                     double duration);

// One axis of a quintic p(t), t in [0, T].
class Quintic {
public:
    void plan(double p0, double v0, double a0, double p1, double T);
    void eval(double t, double& p, double& v, double& a) const;
    double duration() const { return T_; }

private:
    double c_[6] = {}, T_ = 0;
};

// True when the two-axis quintic pair stays inside the envelope (sampled).
bool burst_within(const SeatConfig& cfg, const Quintic q[2]);

} // namespace fovea

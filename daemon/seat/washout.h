// Classical washout for a pitch/roll seat (after Reid & Nahon's classical
// algorithm, reduced to the two rotational degrees of freedom the seat has):
//   - tilt coordination: the low-frequency part of the vehicle's specific
//     force (2nd-order low-pass) becomes a tilt, atan(f/g), so that gravity
//     in the seat frame imitates sustained acceleration; the tilt moves no
//     faster than the perceptual tilt-rate threshold (~3 deg/s), so the
//     occupant feels the force, not the rotation, and its rate changes
//     smoothly (tilt_accel_dps2), so the envelope follows it without overshoot;
//   - rotational channel: the attitude integrated from the vehicle's angular
//     velocity, 2nd-order high-passed, so onsets are felt and every sustained
//     rotation washes back to neutral.
// The seat has no translational axes: the high-frequency specific force has
// no actuator and is dropped. Frames: input x forward, y left, z up
// (fovea_seat.h); output pitch positive nose up, roll positive right side
// down (docs/seat.md). Pure, deterministic, no allocation.
#pragma once

#include "seat_config.h"

namespace fovea {

class WashoutFilter {
public:
    explicit WashoutFilter(const WashoutParams& p = {}) : p_(p) {}
    void reset();
    // One step of dt seconds with the newest cue held. f: specific force
    // m/s^2 (x, y, z), w: angular velocity rad/s (x, y, z).
    void step(const double f[3], const double w[3], double dt);
    double pitch_deg() const { return tilt_[0] + hp_[0].y(); }
    double roll_deg() const { return tilt_[1] + hp_[1].y(); }
    double tilt_deg(int axis) const { return tilt_[axis]; } // the tilt-coordination share
    double rotation_deg(int axis) const { return hp_[axis].y(); } // the high-passed share

private:
    // x'' + 2 zeta omega x' + omega^2 x = omega^2 u (low-pass, y = x).
    struct LowPass2 {
        double x = 0, xd = 0;
        void step(double u, double omega, double zeta, double dt);
    };
    // Attitude from rate, high-passed: Y/U = s/(s^2 + 2 zeta omega s + omega^2)
    // on the rate, i.e. s^2/(...) on its integral.
    struct HighPassRate {
        double x1 = 0, x2 = 0;
        void step(double rate, double omega, double zeta, double dt);
        double y() const { return x2; }
    };

    WashoutParams p_;
    LowPass2 lp_[2];
    HighPassRate hp_[2];
    double tilt_[2] = {0, 0}, tilt_rate_[2] = {0, 0};
};

} // namespace fovea

// A seat's daemon-side configuration: the safety envelope, the washout filter
// and the lease watchdog, from the [device.seat] table of its [[device]]
// (docs/seat.md, "Configuration"). The envelope is the intersection of what
// the configuration asks and what the driver declares; it never exceeds
// +-60 deg (a configuration asking more is refused at load).
#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "adaptor.h"

namespace fovea {

constexpr double kSeatHardLimitDeg = 60.0; // issue 9: "up to 60 degrees of pitch and roll"

struct SeatAxisLimit {
    double min = -20, max = 20;  // deg
    double max_rate = 30;        // deg/s
    double max_accel = 120;      // deg/s^2
    double neutral = 0;          // deg
};

// Classical washout (docs/seat.md, "Motion cueing").
struct WashoutParams {
    double g = 9.80665;             // m/s^2: tilt = atan(f / g)
    double tilt_omega = 2.0;        // rad/s: 2nd-order low-pass on specific force (tilt coordination)
    double tilt_zeta = 1.0;
    double tilt_rate_limit_dps = 3.0; // perceptual threshold of tilt rate
    double tilt_accel_dps2 = 20.0;  // how fast the tilt rate itself may change (smooth onsets, no overshoot)
    double tilt_max_deg = 20.0;     // tilt-coordination share of the envelope
    double hp_omega = 1.0;          // rad/s: 2nd-order high-pass on attitude from angular velocity
    double hp_zeta = 1.0;
    double force_gain = 1.0;        // scale of specific force before tilt
    double rate_gain = 1.0;         // scale of angular velocity before the high-pass
};

enum class OutOfEnvelope { Clamp, Refuse };

struct SeatConfig {
    SeatAxisLimit axis[2];          // 0 pitch, 1 roll
    OutOfEnvelope out_of_envelope = OutOfEnvelope::Clamp;
    double watchdog_ms = 100;       // a controller silent this long loses the lease; the seat goes neutral
    double exit_timeout_s = 10;     // SIGTERM / reload: the most we wait for neutral before stopping
    WashoutParams washout;
};

// Axis indices of a seat's declared axes ("pitch", "roll"): -1 when the device
// is not a seat.
struct SeatAxes {
    int pitch = -1, roll = -1;
    bool valid() const { return pitch >= 0 && roll >= 0; }
};
SeatAxes seat_axes(const Capabilities& caps);
// True when the device declares a "seat.state" output of fovea_seat_state and
// pitch/roll axes.
bool is_seat(const Capabilities& caps);

// Parses t (nullptr = all defaults) against the device's declared axes.
// Throws ConfigError naming file, line and key.
SeatConfig parse_seat_config(const toml::table* t, const std::string& file, const std::string& device,
                             const Capabilities& caps);

} // namespace fovea

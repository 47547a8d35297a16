// The seat's trajectory shaper, on the device's thread: client intents
// (target, burst, cue, neutral, stop) in, one setpoint per device period out,
// always inside the envelope (position, rate and acceleration limits). The
// only way motion reaches a seat driver. Pure and allocation-free: the
// daemon's device runner calls step() once per device tick.
#pragma once

#include <cstdint>

#include "burst_profile.h"
#include "seat_config.h"
#include "washout.h"

namespace fovea {

// What the main thread hands the device thread (a fixed-size queue item).
struct SeatIntent {
    enum Kind : uint32_t { Target, Burst, Cue, Neutral, Stop };
    Kind kind = Stop;
    uint64_t seq = 0;   // the daemon's command number (reported back in seat.state)
    double v[6] = {};   // Target/Burst: pitch, roll (inside the envelope); Cue: f xyz, w xyz
    double duration_s = 0; // Burst: planned rest-to-rest duration
    uint64_t epoch = 0;    // SeatLink::neutral_epoch when queued (older ones are void)
};

class SeatShaper {
public:
    enum class Mode { Track, Burst, Cue, Hold };
    explicit SeatShaper(const SeatConfig& cfg);
    // Start from a known attitude (the device's measured one, or neutral) at rest.
    void reset(double pitch, double roll);
    void apply(const SeatIntent& in);
    void step(double dt); // advance by dt seconds
    double pos(int axis) const { return p_[axis]; }
    double vel(int axis) const { return v_[axis]; }
    double target(int axis) const { return x_[axis]; }
    Mode mode() const { return mode_; }
    uint64_t seq() const { return seq_; }
    bool at_neutral(double tol_deg = 0.05) const;
    bool moving() const;
    const SeatConfig& config() const { return cfg_; }

private:
    void track(double dt, const double ff[2]); // ff: the target's own rate (feed-forward), deg/s
    void enforce(int axis, double dt, double prev_v);

    SeatConfig cfg_;
    Mode mode_ = Mode::Hold;
    double p_[2] = {0, 0}, v_[2] = {0, 0}, a_[2] = {0, 0}, x_[2] = {0, 0};
    Quintic burst_[2];
    double burst_t_ = 0;
    double cue_f_[3] = {0, 0, 0}, cue_w_[3] = {0, 0, 0};
    WashoutFilter washout_;
    uint64_t seq_ = 0;
};

} // namespace fovea

// A pneumatic two-axis seat (pitch, roll), pure and deterministic for a
// given sequence of (command, dt): the ground truth the seat emulators
// report and the seat drivers' tests check against.
//
// Per axis: the valve opens only outside a deadband around the target; the
// cylinder follows with a first-order lag (tau), or as an underdamped second
// order when overshoot > 0 (a step overshoots by that fraction); the rate
// saturates at max_rate (valve flow); the supply pressure scales both the
// rate and the reachable angle (a seat at half pressure reaches half way).
// Faults are flags (docs/seat.md): stall, e-stop (valves vent: the seat
// sinks to neutral and ignores targets), limit switches, drive fault
// (disabled, holds, fault code), and the device's own comm watchdog.
#pragma once

#include <cstdint>

namespace fovea::sim {

struct SeatModelParams {
    double tau_s = 0.12;         // lag of the position loop
    double max_rate_dps = 60;    // rate saturation at full supply
    double deadband_deg = 0.1;   // valve deadband
    double supply_bar = 6;       // supply pressure ...
    double full_supply_bar = 6;  // ... and the pressure that reaches the full range and rate
    double range_deg = 60;       // mechanical range at full supply
    double overshoot = 0;        // 0 = first order; 0 < os < 1 = step overshoot fraction
    double neutral[2] = {0, 0};
    double limit_switch_deg = 0; // > 0: a switch trips at |angle| >= this, motion beyond stops
    bool enabled_at_start = true;
};

struct SeatModelState {
    double pos[2] = {0, 0}, vel[2] = {0, 0}, target[2] = {0, 0};
    bool enabled = true, homed = true, estop = false, fault = false, limit = false, stalled = false,
         watchdog = false; // watchdog: the device's comm timeout sent it to neutral
    uint32_t fault_code = 0;
    uint32_t flags() const; // FOVEA_SEAT_* as the device reports them
};

class SeatModel {
public:
    explicit SeatModel(const SeatModelParams& p);
    void set_target(double pitch, double roll); // ignored under e-stop, fault or while disabled
    void set_enabled(bool on);
    void estop(bool on);
    void fault(uint32_t code);                   // 0 clears
    void stall(bool on);                         // the cylinders stick (pos frozen)
    void watchdog_trip();                        // comm timeout: neutral until the next target
    void step(double dt_s);
    const SeatModelState& state() const { return s_; }
    const SeatModelParams& params() const { return p_; }

private:
    double reach() const;    // reachable |angle| at this supply
    double max_rate() const;
    SeatModelParams p_;
    SeatModelState s_;
};

} // namespace fovea::sim

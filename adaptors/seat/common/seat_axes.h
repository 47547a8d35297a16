// The seat's two axes from its [[device]] table, and the seat.state record.
// Every seat driver (serial, modbus, canopen) declares exactly these axes and
// this output, so the daemon's envelope and stream code see one kind of seat.
//
//   pitch = {min = -30, max = 30, max_rate = 40, neutral = 0}   # deg, deg/s
//   roll  = {min = -30, max = 30, max_rate = 40, neutral = 0}
//
// Limits wider than +-60 deg are a configuration error (the seed's seat).
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "adaptor.h"
#include "fovea_seat.h"

namespace fovea::seat {

constexpr double kHardLimitDeg = 60;
enum Axis { kPitch = 0, kRoll = 1 };

// Parses the optional `pitch` and `roll` tables (defaults: +-30 deg, 40 deg/s).
std::array<AxisSpec, 2> parse_axes(const toml::table& t, const std::string& file);

// `counts_per_deg` (default def, |value| <= limit) of a drive's position
// scale; below 0.001 in magnitude is refused (common/scale.h says why).
double parse_counts_per_deg(const toml::table& t, const std::string& file, double def, double limit);

// Capabilities every seat shares: role actuator, the two axes, output 0 =
// "seat.state" (FOVEA_REC_SEAT_STATE).
Capabilities seat_capabilities(const std::array<AxisSpec, 2>& axes, double rate_hz, std::string model);

// A state record with every measured value NaN.
inline fovea_seat_state blank_state(uint16_t device_id) {
    fovea_seat_state s{};
    s.h.type = FOVEA_REC_SEAT_STATE;
    s.h.size = sizeof s;
    s.h.device_id = device_id;
    s.h.t_device_ns = FOVEA_TIME_NONE;
    s.pitch_deg = s.roll_deg = s.pitch_rate_dps = s.roll_rate_dps = NAN;
    s.cmd_pitch_deg = s.cmd_roll_deg = s.cmd_pitch_rate_dps = s.cmd_roll_rate_dps = NAN;
    return s;
}

// What a driver sends the device this tick, from the daemon's commands:
// SetTarget/Neutral move the setpoint, Stop holds the last measured (or
// commanded) attitude, Release holds too and drops control.
class Setpoint {
public:
    explicit Setpoint(const std::array<AxisSpec, 2>& axes);
    // Applies one command; measured may be NaN (no feedback).
    void apply(const DeviceCommand& c, double meas_pitch, double meas_roll);
    // Advance one tick of dt seconds (the commanded rate is the difference).
    void tick(double dt);
    double pitch() const { return cur_[0]; }
    double roll() const { return cur_[1]; }
    double rate(int axis) const { return rate_[axis]; }
    uint64_t seq() const { return seq_; }
    bool controlled() const { return controlled_; }
    // Fills the cmd_* fields and command_seq.
    void fill(fovea_seat_state& s) const;

private:
    std::array<AxisSpec, 2> axes_;
    double cur_[2], prev_[2], rate_[2] = {0, 0};
    uint64_t seq_ = 0;
    bool controlled_ = false;
};

// Measured rates from successive positions (deg/s), for transports whose
// feedback has positions only.
class RateEstimator {
public:
    void update(int64_t t_ns, double pitch, double roll);
    double pitch_rate() const { return r_[0]; }
    double roll_rate() const { return r_[1]; }
    // The last update changed the attitude (FOVEA_SEAT_MOVING): from the
    // positions alone, so a replayed log flags the same records.
    bool moving() const { return moving_; }

private:
    int64_t t_ = 0;
    double p_[2] = {NAN, NAN}, r_[2] = {NAN, NAN};
    bool moving_ = false;
};

} // namespace fovea::seat

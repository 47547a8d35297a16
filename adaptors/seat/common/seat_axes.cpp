#include "common/seat_axes.h"

#include <algorithm>

#include "common/scale.h"
#include "config_error.h"

namespace fovea::seat {

namespace {
AxisSpec parse_axis(const toml::table& t, const std::string& f, const char* name) {
    AxisSpec a{name, "deg", -30, 30, 40, 0};
    const toml::node* n = t.get(name);
    if (!n) return a;
    const toml::table* at = n->as_table();
    if (!at) config_fail(f, n, name, "expected a table {min = .., max = .., max_rate = .., neutral = ..} in degrees");
    reject_unknown_keys(*at, f, {"min", "max", "max_rate", "neutral"}, fmt::format("the seat's {} axis", name));
    a.min = get_or<double>(*at, f, "min", a.min, -kHardLimitDeg, kHardLimitDeg);
    a.max = get_or<double>(*at, f, "max", a.max, -kHardLimitDeg, kHardLimitDeg);
    if (!(a.min < a.max)) config_fail(f, at->get("max"), "max", "must be greater than min");
    a.max_rate = get_or<double>(*at, f, "max_rate", a.max_rate, 0.1, 500.0);
    a.neutral = get_or<double>(*at, f, "neutral", 0.0, a.min, a.max);
    return a;
}
} // namespace

std::array<AxisSpec, 2> parse_axes(const toml::table& t, const std::string& file) {
    return {parse_axis(t, file, "pitch"), parse_axis(t, file, "roll")};
}

double parse_counts_per_deg(const toml::table& t, const std::string& f, double def, double limit) {
    const double v = get_or<double>(t, f, "counts_per_deg", def, -limit, limit);
    if (!counts_per_deg_ok(v))
        config_fail(f, t.get("counts_per_deg"), "counts_per_deg",
                    "must be at least 0.001 in magnitude (one count at most 1000 deg)");
    return v;
}

Capabilities seat_capabilities(const std::array<AxisSpec, 2>& axes, double rate_hz, std::string model) {
    Capabilities c;
    c.flags = FOVEA_CAP_ACTUATOR;
    c.roles = {kRoleActuator};
    c.nominal_rate_hz = rate_hz;
    c.model = std::move(model);
    c.outputs = {{"seat.state", FOVEA_REC_SEAT_STATE, sizeof(fovea_seat_state), 2048}};
    c.axes = {axes[0], axes[1]};
    return c;
}

Setpoint::Setpoint(const std::array<AxisSpec, 2>& axes) : axes_(axes) {
    for (int i = 0; i < 2; ++i) cur_[i] = prev_[i] = axes_[i].neutral;
}

void Setpoint::apply(const DeviceCommand& c, double meas_pitch, double meas_roll) {
    const double meas[2] = {meas_pitch, meas_roll};
    switch (c.op) {
    case DeviceCommand::SetTarget:
        // The daemon's envelope shaped it already; clamping again costs nothing
        // and keeps a wrong queue entry off the wire.
        for (int i = 0; i < 2 && i < int(c.axis_count); ++i)
            if (std::isfinite(c.target[i])) cur_[i] = std::clamp(c.target[i], axes_[i].min, axes_[i].max);
        controlled_ = true;
        break;
    case DeviceCommand::Neutral:
        for (int i = 0; i < 2; ++i) cur_[i] = axes_[i].neutral;
        controlled_ = true;
        break;
    case DeviceCommand::Stop:
    case DeviceCommand::Release:
        for (int i = 0; i < 2; ++i)
            if (std::isfinite(meas[i])) cur_[i] = std::clamp(meas[i], axes_[i].min, axes_[i].max);
        controlled_ = false;
        break;
    default: return; // text lines mean nothing to a seat
    }
    seq_ = c.seq;
}

void Setpoint::tick(double dt) {
    for (int i = 0; i < 2; ++i) {
        rate_[i] = dt > 0 ? (cur_[i] - prev_[i]) / dt : 0;
        prev_[i] = cur_[i];
    }
}

void Setpoint::fill(fovea_seat_state& s) const {
    s.cmd_pitch_deg = float(cur_[0]);
    s.cmd_roll_deg = float(cur_[1]);
    s.cmd_pitch_rate_dps = float(rate_[0]);
    s.cmd_roll_rate_dps = float(rate_[1]);
    s.command_seq = seq_;
    if (controlled_) s.flags |= FOVEA_SEAT_CONTROLLED;
}

void RateEstimator::update(int64_t t_ns, double pitch, double roll) {
    const double v[2] = {pitch, roll};
    const double dt = double(t_ns - t_) * 1e-9;
    if (t_ != 0 && dt < 1e-4) return; // same read: no new interval to differentiate over
    moving_ = false;
    for (int i = 0; i < 2; ++i) {
        if (std::isfinite(p_[i]) && std::isfinite(v[i]) && std::fabs(v[i] - p_[i]) > 1e-6) moving_ = true;
        if (std::isfinite(p_[i]) && std::isfinite(v[i])) r_[i] = (v[i] - p_[i]) / dt;
        else if (!std::isfinite(v[i])) r_[i] = NAN;
        p_[i] = v[i];
    }
    t_ = t_ns;
}

} // namespace fovea::seat

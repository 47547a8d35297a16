#include "seat_config.h"

#include <algorithm>
#include <cmath>

#include "config_error.h"
#include "fovea_seat.h"

namespace fovea {

SeatAxes seat_axes(const Capabilities& caps) {
    SeatAxes a;
    for (size_t i = 0; i < caps.axes.size(); ++i) {
        if (caps.axes[i].name == "pitch") a.pitch = int(i);
        if (caps.axes[i].name == "roll") a.roll = int(i);
    }
    return a;
}

bool is_seat(const Capabilities& caps) {
    if (!caps.roles.has(kRoleActuator) || caps.axes.size() != 2 || !seat_axes(caps).valid()) return false;
    return std::any_of(caps.outputs.begin(), caps.outputs.end(), [](const OutputDecl& o) {
        return o.kind == "seat.state" && o.record_type == FOVEA_REC_SEAT_STATE;
    });
}

namespace {

void parse_axis(const toml::table& root, const std::string& f, const char* name, const AxisSpec& declared,
                SeatAxisLimit& a) {
    const std::string k = name;
    auto key = [&](const char* suffix) { return k + suffix; };
    const double lim = get_or<double>(root, f, key("_max_deg"), 20.0, 0.0, 1e9);
    if (lim > kSeatHardLimitDeg)
        config_fail(f, root.get(key("_max_deg")), key("_max_deg"),
                    fmt::format("{} deg is outside the seat's hard limit of +-{} deg", lim, kSeatHardLimitDeg));
    a.min = std::max(-lim, declared.min);
    a.max = std::min(lim, declared.max);
    if (!(a.min <= 0 && a.max >= 0))
        config_fail(f, root.get(key("_max_deg")), key("_max_deg"),
                    fmt::format("the envelope [{}, {}] deg of {} (config and driver limits) does not contain 0",
                                a.min, a.max, name));
    a.max_rate = get_or<double>(root, f, key("_rate_dps"), 30.0, 0.1, 1000.0);
    if (declared.max_rate > 0) a.max_rate = std::min(a.max_rate, declared.max_rate);
    a.max_accel = get_or<double>(root, f, key("_accel_dps2"), 120.0, 0.1, 10000.0);
    a.neutral = std::clamp(declared.neutral, a.min, a.max);
}

} // namespace

SeatConfig parse_seat_config(const toml::table* t, const std::string& f, const std::string& device,
                             const Capabilities& caps) {
    SeatConfig c;
    static const toml::table kEmpty;
    const toml::table& tab = t ? *t : kEmpty;
    reject_unknown_keys(tab, f,
                        {"pitch_max_deg", "roll_max_deg", "pitch_rate_dps", "roll_rate_dps", "pitch_accel_dps2",
                         "roll_accel_dps2", "out_of_envelope", "watchdog_ms", "exit_timeout_s", "washout"},
                        fmt::format("[device.seat] of \"{}\"", device));
    const SeatAxes ax = seat_axes(caps);
    parse_axis(tab, f, "pitch", caps.axes[size_t(ax.pitch)], c.axis[0]);
    parse_axis(tab, f, "roll", caps.axes[size_t(ax.roll)], c.axis[1]);
    const std::string mode = get_or<std::string>(tab, f, "out_of_envelope", "clamp");
    if (mode != "clamp" && mode != "refuse")
        config_fail(f, tab.get("out_of_envelope"), "out_of_envelope", "expected \"clamp\" or \"refuse\"");
    c.out_of_envelope = mode == "clamp" ? OutOfEnvelope::Clamp : OutOfEnvelope::Refuse;
    c.watchdog_ms = get_or<double>(tab, f, "watchdog_ms", 100.0, 10.0, 10000.0);
    c.exit_timeout_s = get_or<double>(tab, f, "exit_timeout_s", 10.0, 0.0, 120.0);
    if (const toml::node* n = tab.get("washout")) {
        const toml::table* w = n->as_table();
        if (!w) config_fail(f, n, "washout", "expected a table [device.seat.washout]");
        reject_unknown_keys(*w, f,
                            {"g", "tilt_omega", "tilt_zeta", "tilt_rate_limit_dps", "tilt_accel_dps2", "tilt_max_deg", "hp_omega",
                             "hp_zeta", "force_gain", "rate_gain"},
                            "[device.seat.washout]");
        WashoutParams& p = c.washout;
        p.g = get_or<double>(*w, f, "g", p.g, 1.0, 100.0);
        p.tilt_omega = get_or<double>(*w, f, "tilt_omega", p.tilt_omega, 0.01, 100.0);
        p.tilt_zeta = get_or<double>(*w, f, "tilt_zeta", p.tilt_zeta, 0.1, 10.0);
        p.tilt_rate_limit_dps = get_or<double>(*w, f, "tilt_rate_limit_dps", p.tilt_rate_limit_dps, 0.1, 100.0);
        p.tilt_accel_dps2 = get_or<double>(*w, f, "tilt_accel_dps2", p.tilt_accel_dps2, 0.1, 1000.0);
        p.tilt_max_deg = get_or<double>(*w, f, "tilt_max_deg", p.tilt_max_deg, 0.0, kSeatHardLimitDeg);
        p.hp_omega = get_or<double>(*w, f, "hp_omega", p.hp_omega, 0.01, 100.0);
        p.hp_zeta = get_or<double>(*w, f, "hp_zeta", p.hp_zeta, 0.1, 10.0);
        p.force_gain = get_or<double>(*w, f, "force_gain", p.force_gain, 0.0, 10.0);
        p.rate_gain = get_or<double>(*w, f, "rate_gain", p.rate_gain, 0.0, 10.0);
    }
    return c;
}

} // namespace fovea

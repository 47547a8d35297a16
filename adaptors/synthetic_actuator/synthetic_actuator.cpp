#include "synthetic_actuator.h"

#include <cmath>

#include "config_error.h"
#include "fovea_seat.h"
#include "foundation/clock.h"
#include "plant.h"

namespace fovea {
namespace {

struct Options {
    std::vector<AxisSpec> axes;
    double rate_hz = 250;
    double tolerance = 1e-3;
    bool seat = false; // a motion seat: axes pitch/roll, output seat.state (docs/seat.md)
};

AxisSpec parse_axis(const toml::table& t, const std::string& f) {
    reject_unknown_keys(t, f, {"name", "unit", "min", "max", "max_rate", "neutral"}, "an axis of a synthetic_actuator");
    AxisSpec a;
    a.name = get_or<std::string>(t, f, "name", "");
    if (a.name.empty() || a.name.size() > 31) config_fail(f, &t, "name", "every axis needs a name of 1 to 31 characters");
    a.unit = get_or<std::string>(t, f, "unit", "deg");
    a.min = get_or<double>(t, f, "min", -30.0, -1e6, 1e6);
    a.max = get_or<double>(t, f, "max", 30.0, -1e6, 1e6);
    if (!(a.min < a.max)) config_fail(f, t.get("max"), "max", "must be greater than min");
    a.max_rate = get_or<double>(t, f, "max_rate", 60.0, 0.0, 1e6);
    a.neutral = get_or<double>(t, f, "neutral", 0.0, a.min, a.max);
    return a;
}

Options parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f, {"name", "driver", "axes", "rate_hz", "tolerance", "kind"}, "a synthetic_actuator [[device]]");
    Options o;
    o.seat = get_or<std::string>(t, f, "kind", "actuator") == "seat";
    if (const toml::node* k = t.get("kind"); k && !o.seat && k->value_or(std::string()) != "actuator")
        config_fail(f, k, "kind", "expected \"actuator\" or \"seat\"");
    o.rate_hz = get_or<double>(t, f, "rate_hz", 250.0, 1.0, 5000.0);
    o.tolerance = get_or<double>(t, f, "tolerance", 1e-3, 0.0, 1e6);
    if (const toml::node* n = t.get("axes")) {
        const toml::array* arr = n->as_array();
        if (!arr || arr->empty() || arr->size() > FOVEA_CMD_MAX_AXES)
            config_fail(f, n, "axes", fmt::format("expected 1 to {} axis tables {{name=.., min=.., max=..}}", FOVEA_CMD_MAX_AXES));
        for (const toml::node& e : *arr) {
            const toml::table* at = e.as_table();
            if (!at) config_fail(f, &e, "axes", "each axis is an inline table {name=.., unit=.., min=.., max=..}");
            o.axes.push_back(parse_axis(*at, f));
        }
    } else if (o.seat) {
        o.axes = {AxisSpec{"pitch", "deg", -60, 60, 90, 0}, AxisSpec{"roll", "deg", -60, 60, 90, 0}};
    } else {
        o.axes.push_back(AxisSpec{"position", "deg", -30, 30, 60, 0});
    }
    if (o.seat && (o.axes.size() != 2 || o.axes[0].name != "pitch" || o.axes[1].name != "roll"))
        config_fail(f, t.get("axes"), "axes", "a synthetic seat has exactly the axes \"pitch\" and \"roll\"");
    return o;
}

class SyntheticActuator final : public Adaptor {
public:
    explicit SyntheticActuator(Options o) : o_(std::move(o)) {}

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = FOVEA_CAP_ACTUATOR | FOVEA_CAP_DEVICE_TIME;
        c.roles = {kRoleActuator};
        c.nominal_rate_hz = o_.rate_hz;
        c.model = fmt::format("synthetic actuator, {} axis/axes", o_.axes.size());
        c.outputs = {{"actuator.state", FOVEA_REC_ACTUATOR_STATE, sizeof(fovea_actuator_state), 2048}};
        if (o_.seat) {
            c.model = "synthetic motion seat (pitch, roll)";
            c.outputs = {{"seat.state", FOVEA_REC_SEAT_STATE, sizeof(fovea_seat_state), 2048}};
        }
        c.axes = o_.axes;
        return c;
    }

    void open() override {}
    void close() noexcept override {}

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        ActuatorPlant plant(o_.axes, o_.tolerance); // a restart is a fresh plant at neutral
        const int64_t period = int64_t(std::llround(1e9 / o_.rate_hz));
        const int64_t start = mono_ns();
        int64_t last = start;
        uint64_t k = 0;
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        DeviceCommand cmd;
        while (!stop.load(std::memory_order_relaxed)) {
            sleep_until_ns(start + int64_t(++k) * period);
            const int64_t now = mono_ns();
            plant.step(double(now - last) * 1e-9); // the plant moves over the time that passed...
            last = now;
            while (sink.next_command(cmd)) plant.command(cmd); // ...then takes what arrived meanwhile
            fovea_actuator_state s{};
            s.h.t_host_ns = now;
            s.h.t_device_ns = now - start; // plant time: the dt the rate limit applied to
            plant.state(s);
            if (o_.seat) publish_seat(sink, s);
            else sink.publish(0, &s);
        }
    }

private:
    // The plant's truth as a seat's state; the daemon adds its own flags and
    // the commanded setpoint.
    static void publish_seat(SampleSink& sink, const fovea_actuator_state& a) {
        fovea_seat_state st{};
        st.h.t_host_ns = a.h.t_host_ns;
        st.h.t_device_ns = a.h.t_device_ns;
        st.flags = FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED | ((a.h.flags & FOVEA_ACT_MOVING) ? FOVEA_SEAT_MOVING : 0);
        st.command_seq = a.command_seq;
        st.pitch_deg = a.position[0];
        st.roll_deg = a.position[1];
        st.pitch_rate_dps = a.velocity[0];
        st.roll_rate_dps = a.velocity[1];
        st.cmd_pitch_deg = a.target[0];
        st.cmd_roll_deg = a.target[1];
        sink.publish(0, &st);
    }

    Options o_;
};

} // namespace

std::unique_ptr<Adaptor> make_synthetic_actuator(const DeviceConfig& cfg) {
    return std::make_unique<SyntheticActuator>(parse(cfg));
}

} // namespace fovea

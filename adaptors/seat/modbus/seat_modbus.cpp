// Modbus seat adaptor: libmodbus is the transport (RTU on a serial line or
// pty, TCP to a drive or valve terminal), the state machine:
//   open:  connect -> comm-timeout register (the device's own watchdog, so a
//          crashed daemon leaves the seat neutral) -> enable coil/register;
//          no answer -> DeviceError (retried by the device loop)
//   run:   every tick write the setpoint (FC 16, or FC 06 per axis), count
//          the heartbeat register up, read the feedback block (FC 04/03)
//          and publish one seat.state; a late, missing or garbled reply to
//          any of them sets FOVEA_SEAT_COMM_LOSS for that tick (measured =
//          NaN when it was the feedback's); an
//          exception reply is reported once as a status message; no good
//          reply for lost_after_ms, or a dropped connection -> DeviceError
//   close: targets at neutral, disable (best effort).
#include "modbus/seat_modbus.h"

#include <modbus/modbus.h>

#include <algorithm>
#include <array>
#include <cerrno>

#include <fmt/format.h>

#include "adaptor_util.h"
#include "common/seat_axes.h"
#include "modbus/codec.h"

namespace fovea {
namespace {

using seat_modbus::RegisterMap;

struct Options {
    bool tcp = false;
    std::string path, host = "127.0.0.1";
    int port = 502;
    SerialSettings serial;
    int slave = 1;
    std::array<AxisSpec, 2> axes;
    double rate_hz = 50;
    int timeout_ms = 40, lost_after_ms = 3000, comm_timeout_ms = 250;
    bool disable_on_close = true;
    RegisterMap map;
};

int get_addr(const toml::table& t, const std::string& f, const char* key, int fallback, int hi = 65535) {
    return get_or<int>(t, f, key, fallback, -1, hi);
}

void get_pair(const toml::table& t, const std::string& f, const char* key, int out[2], bool allow_none) {
    const toml::node* n = t.get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (allow_none && a && a->empty()) {
        out[0] = out[1] = -1;
        return;
    }
    if (!a || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer())
        config_fail(f, n, key, allow_none ? "expected [pitch, roll] register addresses, or [] for none"
                                          : "expected [pitch, roll] register addresses");
    for (int i = 0; i < 2; ++i) {
        const int64_t v = *(*a)[size_t(i)].value<int64_t>();
        if (v < 0 || v > 65534) config_fail(f, &(*a)[size_t(i)], key, "a register address is 0..65534");
        out[i] = int(v);
    }
}

void parse_bits(const toml::table& t, const std::string& f, seat_modbus::StatusBits& b) {
    const toml::node* n = t.get("status_bits");
    if (!n) return;
    const toml::table* s = n->as_table();
    if (!s) config_fail(f, n, "status_bits", "expected {enabled = 0, homed = 1, fault = 2, limit = 3, estop = 4} (-1 = none)");
    reject_unknown_keys(*s, f, {"enabled", "homed", "fault", "limit", "estop"}, "status_bits");
    b.enabled = get_or<int>(*s, f, "enabled", b.enabled, -1, 15);
    b.homed = get_or<int>(*s, f, "homed", b.homed, -1, 15);
    b.fault = get_or<int>(*s, f, "fault", b.fault, -1, 15);
    b.limit = get_or<int>(*s, f, "limit", b.limit, -1, 15);
    b.estop = get_or<int>(*s, f, "estop", b.estop, -1, 15);
}

Options parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "transport", "path", "baud", "framing", "rtscts", "host", "port", "slave",
                         "rate_hz", "timeout_ms", "lost_after_ms", "pitch", "roll", "target_registers",
                         "actual_registers", "feedback_table", "status_register", "alarm_register", "status_bits",
                         "heartbeat_register", "comm_timeout_register", "comm_timeout_ms", "enable_coil",
                         "enable_register", "enable_value", "disable_value", "disable_on_close", "value_type",
                         "counts_per_deg", "counts_offset"},
                        "a seat_modbus [[device]]");
    Options o;
    const std::string tr = get_or<std::string>(t, f, "transport", "rtu");
    if (tr != "rtu" && tr != "tcp") config_fail(f, t.get("transport"), "transport", "expected \"rtu\" or \"tcp\"");
    o.tcp = tr == "tcp";
    if (o.tcp) {
        o.host = get_or<std::string>(t, f, "host", o.host);
        o.port = get_or<int>(t, f, "port", 502, 1, 65535);
    } else {
        o.path = get_or<std::string>(t, f, "path", "");
        if (o.path.empty()) config_fail(f, &t, "path", "a Modbus RTU seat needs the serial device path");
        o.serial = get_serial(t, f, 115200);
    }
    o.slave = get_or<int>(t, f, "slave", 1, 1, 247);
    o.axes = seat::parse_axes(t, f);
    o.rate_hz = get_or<double>(t, f, "rate_hz", 50.0, 1.0, 500.0);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 40, 5, 1000);
    o.lost_after_ms = get_or<int>(t, f, "lost_after_ms", 3000, 100, 60000);
    RegisterMap& m = o.map;
    get_pair(t, f, "target_registers", m.target, false);
    get_pair(t, f, "actual_registers", m.actual, true);
    const std::string table = get_or<std::string>(t, f, "feedback_table", "input");
    if (table != "input" && table != "holding")
        config_fail(f, t.get("feedback_table"), "feedback_table", "expected \"input\" (FC 04) or \"holding\" (FC 03)");
    m.actual_in_input = table == "input";
    m.status = get_addr(t, f, "status_register", m.status);
    m.alarm = get_addr(t, f, "alarm_register", m.alarm);
    parse_bits(t, f, m.bits);
    m.heartbeat = get_addr(t, f, "heartbeat_register", m.heartbeat);
    m.comm_timeout = get_addr(t, f, "comm_timeout_register", m.comm_timeout);
    o.comm_timeout_ms = get_or<int>(t, f, "comm_timeout_ms", 250, 10, 65535);
    m.enable_coil = get_addr(t, f, "enable_coil", m.enable_coil);
    m.enable_register = get_addr(t, f, "enable_register", m.enable_register);
    m.enable_value = get_or<uint16_t>(t, f, "enable_value", 1);
    m.disable_value = get_or<uint16_t>(t, f, "disable_value", 0);
    o.disable_on_close = get_or<bool>(t, f, "disable_on_close", true);
    const std::string vt = get_or<std::string>(t, f, "value_type", "int16");
    if (!seat_modbus::parse_value_type(vt, m.type))
        config_fail(f, t.get("value_type"), "value_type", "expected \"int16\", \"uint16\" or \"int32\"");
    m.counts_per_deg = seat::parse_counts_per_deg(t, f, 100.0, 1e9);
    m.counts_offset = get_or<double>(t, f, "counts_offset", 0.0, -1e9, 1e9);
    if (seat_modbus::feedback_block(m).count > MODBUS_MAX_READ_REGISTERS)
        config_fail(f, &t, "actual_registers", "actual, status and alarm registers must lie within 125 registers of each other");
    // The axes must fit the registers (a clamped target on the wire would lie).
    const seat::LinearScale sc = m.scale();
    for (int i = 0; i < 2; ++i)
        for (double d : {o.axes[i].min, o.axes[i].max}) {
            const double c = d * m.counts_per_deg + m.counts_offset;
            if (c < double(sc.lo) || c > double(sc.hi))
                config_fail(f, t.get(o.axes[i].name), o.axes[i].name,
                            fmt::format("{} deg is {} counts: outside what a {} register holds", d, c, vt));
        }
    return o;
}

// Errors that mean the link itself is gone (reconnect), not one bad reply.
bool link_gone(int e) {
    return e == ECONNRESET || e == EPIPE || e == EBADF || e == ENOTCONN || e == ECONNREFUSED || e == EIO ||
           e == ENXIO || e == ENODEV;
}
// The device answered with a Modbus exception (it is there, it refused).
bool exception_reply(int e) { return e >= EMBXILFUN && e <= EMBXGTAR; }

class SeatModbus final : public Adaptor {
public:
    SeatModbus(const DeviceConfig& cfg, Options o) : cfg_(cfg), o_(std::move(o)), block_(seat_modbus::feedback_block(o_.map)) {}
    ~SeatModbus() override { close(); }

    Capabilities capabilities() const override {
        return seat::seat_capabilities(
            o_.axes, o_.rate_hz,
            o_.tcp ? fmt::format("Modbus TCP seat {}:{} unit {}", o_.host, o_.port, o_.slave)
                   : fmt::format("Modbus RTU seat {} slave {}", o_.path, o_.slave));
    }

    void open() override {
        close();
        ctx_ = o_.tcp ? modbus_new_tcp_pi(o_.host.c_str(), std::to_string(o_.port).c_str())
                      : modbus_new_rtu(o_.path.c_str(), o_.serial.baud, o_.serial.parity, o_.serial.data_bits,
                                       o_.serial.stop_bits);
        if (!ctx_) throw DeviceError(fmt::format("{}: modbus context: {}", where(), modbus_strerror(errno)), uint32_t(errno));
        modbus_set_slave(ctx_, o_.slave);
        if (modbus_connect(ctx_) == -1) {
            const int e = errno;
            free_ctx();
            throw DeviceError(fmt::format("{}: connect: {}", where(), modbus_strerror(e)), uint32_t(e));
        }
        // RS-232 mode on purpose: RS-485 needs TIOCSRS485, which ptys (and
        // USB adaptors that switch direction themselves) refuse.
        modbus_set_response_timeout(ctx_, 0, uint32_t(o_.timeout_ms) * 1000);
        modbus_set_byte_timeout(ctx_, 0, uint32_t(std::max(5, o_.timeout_ms / 2)) * 1000);
        sp_ = seat::Setpoint(o_.axes);
        // The device's own watchdog first: from here on a dead host means neutral.
        if (o_.map.comm_timeout >= 0) must(modbus_write_register(ctx_, o_.map.comm_timeout, o_.comm_timeout_ms), "write comm-timeout register");
        write_targets(); // neutral before enabling: the seat must not jump to a stale target
        if (o_.map.enable_coil >= 0) must(modbus_write_bit(ctx_, o_.map.enable_coil, 1), "write enable coil");
        if (o_.map.enable_register >= 0)
            must(modbus_write_register(ctx_, o_.map.enable_register, o_.map.enable_value), "write enable register");
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!ctx_) throw DeviceError("seat_modbus: run() before open()");
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        const int64_t period = int64_t(1e9 / o_.rate_hz);
        int64_t next = mono_ns(), last_ok = next, last_tick = next;
        double meas[2] = {NAN, NAN};
        seat::RateEstimator rates;
        DeviceCommand cmd;
        uint16_t regs[MODBUS_MAX_READ_REGISTERS];
        int last_err = 0;
        uint16_t beat = 0;
        while (!stop.load(std::memory_order_relaxed)) {
            // Slices of at most 50 ms: a stop is noticed before the next transaction, at any rate.
            while (!stop.load(std::memory_order_relaxed) && mono_ns() < next) sleep_until_ns(std::min(next, mono_ns() + 50'000'000));
            if (stop.load(std::memory_order_relaxed)) break;
            int64_t now = mono_ns();
            next += period;
            if (now - next > 100'000'000) next = now + period;
            while (sink.next_command(cmd)) sp_.apply(cmd, meas[0], meas[1]);
            sp_.tick(double(now - last_tick) * 1e-9);
            last_tick = now;
            int err = 0;
            // A failed transaction drops what is left of its reply at once, so
            // a garbled or torn reply cannot poison the next request's.
            auto failed = [&](int e) {
                if (!exception_reply(e) && !link_gone(e)) modbus_flush(ctx_);
                if (!err) err = e;
            };
            if (!write_targets()) failed(errno);
            if (o_.map.heartbeat >= 0 && modbus_write_register(ctx_, o_.map.heartbeat, ++beat) == -1) failed(errno);
            fovea_seat_state s = seat::blank_state(cfg_.device_id);
            bool got = false;
            if (block_.count > 0) {
                const int rc = o_.map.actual_in_input ? modbus_read_input_registers(ctx_, block_.start, block_.count, regs)
                                                      : modbus_read_registers(ctx_, block_.start, block_.count, regs);
                if (rc == block_.count) got = true;
                else failed(rc == -1 ? errno : EMBBADDATA);
            } else {
                got = err == 0; // nothing to read: a written target is the device's answer
            }
            const int64_t t = mono_ns();
            if (err) {
                if (link_gone(err)) throw DeviceError(fmt::format("{}: {}", where(), modbus_strerror(err)), uint32_t(err));
                if (err != last_err)
                    sink.status(FOVEA_DEV_STREAMING, uint32_t(err), fmt::format("{}: {}", where(), modbus_strerror(err)));
            } else if (last_err) {
                sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
            }
            last_err = err;
            if (got && block_.count > 0) {
                const seat_modbus::Feedback fb = seat_modbus::decode_feedback(o_.map, block_, regs);
                meas[0] = fb.pitch, meas[1] = fb.roll;
                rates.update(t, meas[0], meas[1]);
                seat_modbus::fill_measured(fb, rates, s);
            }
            if (got) last_ok = t;
            // Any late, missing or garbled reply flags the tick, the setpoint's
            // and the heartbeat's too: the drive may not have the target. An
            // exception reply is an answer (reported above), not a loss.
            if (!got || (err && !exception_reply(err))) s.flags |= FOVEA_SEAT_COMM_LOSS;
            s.h.t_host_ns = t;
            sp_.fill(s);
                sink.publish(0, &s);
            if (stop.load(std::memory_order_relaxed)) break;
            if (t - last_ok > int64_t(o_.lost_after_ms) * 1'000'000)
                throw DeviceError(fmt::format("{}: no good reply for {} ms (last: {})", where(), o_.lost_after_ms,
                                              modbus_strerror(last_err)),
                                  ETIMEDOUT);
        }
    }

    void close() noexcept override {
        if (!ctx_) return;
        sp_ = seat::Setpoint(o_.axes);
        write_targets(); // best effort: the link may be gone
        if (o_.disable_on_close) {
            if (o_.map.enable_coil >= 0) modbus_write_bit(ctx_, o_.map.enable_coil, 0);
            if (o_.map.enable_register >= 0) modbus_write_register(ctx_, o_.map.enable_register, o_.map.disable_value);
        }
        free_ctx();
    }

private:
    std::string where() const {
        return o_.tcp ? fmt::format("modbus tcp {}:{} unit {}", o_.host, o_.port, o_.slave)
                      : fmt::format("modbus rtu {} slave {}", o_.path, o_.slave);
    }
    void must(int rc, const char* what) {
        if (rc != -1) return;
        const int e = errno;
        free_ctx();
        throw DeviceError(fmt::format("{}: {}: {}", where(), what, modbus_strerror(e)), uint32_t(e));
    }
    bool write_targets() {
        uint16_t r[4];
        const int n0 = seat_modbus::encode_value(o_.map, sp_.pitch(), r);
        const int n1 = seat_modbus::encode_value(o_.map, sp_.roll(), r + n0);
        if (seat_modbus::targets_adjacent(o_.map)) return modbus_write_registers(ctx_, o_.map.target[0], n0 + n1, r) != -1;
        if (n0 == 1)
            return modbus_write_register(ctx_, o_.map.target[0], r[0]) != -1 &&
                   modbus_write_register(ctx_, o_.map.target[1], r[1]) != -1;
        return modbus_write_registers(ctx_, o_.map.target[0], 2, r) != -1 &&
               modbus_write_registers(ctx_, o_.map.target[1], 2, r + 2) != -1;
    }
    void free_ctx() {
        if (!ctx_) return;
        modbus_close(ctx_);
        modbus_free(ctx_);
        ctx_ = nullptr;
    }

    DeviceConfig cfg_;
    Options o_;
    seat_modbus::Block block_;
    modbus_t* ctx_ = nullptr;
    seat::Setpoint sp_{o_.axes};
};

} // namespace

std::unique_ptr<Adaptor> make_seat_modbus(const DeviceConfig& cfg) {
    return std::make_unique<SeatModbus>(cfg, parse(cfg));
}

} // namespace fovea

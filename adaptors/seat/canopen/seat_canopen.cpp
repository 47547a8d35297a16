// CANopen seat adaptor: two CiA 402 drives (pitch node, roll node) on one
// bus (can_bus.h: SocketCAN or the Unix test bus). The state machine:
//   open:  NMT pre-operational -> SDO set-up per drive (supported modes,
//          producer heartbeat 0x1017, heartbeat consumer 0x1016:01 on the
//          host's heartbeat so a crashed daemon faults the drive into its
//          safe reaction, mode 0x6060, CSP interpolation period 0x60C2,
//          software limits 0x607D from the axis limits, RPDO1/TPDO1
//          mapping) -> read the actual position (the first target, so
//          enabling never jumps) -> NMT start -> controlword walk
//          (shutdown, switch on, enable operation; a fault first gets a
//          fault-reset edge) until both drives report Operation enabled
//   run:   every tick RPDO1 (controlword, target) per drive, then SYNC (CSP)
//          or the new-set-point handshake (PP); the host heartbeat; TPDO1
//          gives statusword + position; EMCY frames give the fault code.
//          A fault, an e-stop or any other drop out of Operation enabled is
//          latched (the drives stay down): only a Neutral command re-arms
//          them, holding where they stand. No TPDO or heartbeat for
//          lost_after_ms -> DeviceError.
//   close: controlword shutdown, heartbeat consumer off, NMT pre-operational.
#include "canopen/seat_canopen.h"

#include <array>
#include <cerrno>
#include <cmath>

#include <fmt/format.h>

#include "adaptor_util.h"
#include "canopen/can_bus.h"
#include "canopen/candump_log.h"
#include "canopen/codec.h"
#include "common/scale.h"
#include "common/seat_axes.h"

namespace fovea {
namespace {

using namespace seat_canopen;

struct Options {
    std::string bus;
    uint8_t node[2] = {1, 2};
    uint8_t host_node = 127;
    bool csp = true;
    double rate_hz = 100;
    double counts_per_deg = 1000, counts_offset = 0;
    int heartbeat_ms = 100, consumer_timeout_ms = 300, sdo_timeout_ms = 100, enable_timeout_ms = 1500,
        lost_after_ms = 1000;
    bool software_limits = true;
    int homed_bit = 15, estop_bit = 14;
    std::array<AxisSpec, 2> axes;
    std::string log, config_inline; // the raw candump log; the table it replays with
};

Options parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f,
                        {"name", "driver", "bus", "nodes", "host_node", "mode", "rate_hz", "counts_per_deg",
                         "counts_offset", "heartbeat_ms", "consumer_timeout_ms", "sdo_timeout_ms", "enable_timeout_ms",
                         "lost_after_ms", "software_limits", "homed_bit", "estop_bit", "pitch", "roll", "log"},
                        "a seat_canopen [[device]]");
    Options o;
    o.bus = get_or<std::string>(t, f, "bus", "");
    std::string why;
    if (!valid_bus_spec(o.bus, &why)) config_fail(f, t.get("bus") ? t.get("bus") : &t, "bus", why);
    if (const toml::node* n = t.get("nodes")) {
        const toml::array* a = n->as_array();
        if (!a || a->size() != 2) config_fail(f, n, "nodes", "expected [pitch node, roll node], each 1..127");
        for (int i = 0; i < 2; ++i) {
            auto v = (*a)[size_t(i)].value<int64_t>();
            if (!v || *v < 1 || *v > 127) config_fail(f, &(*a)[size_t(i)], "nodes", "a node id is 1..127");
            o.node[i] = uint8_t(*v);
        }
        if (o.node[0] == o.node[1]) config_fail(f, n, "nodes", "the two axes need two drives (two node ids)");
    }
    o.host_node = uint8_t(get_or<int>(t, f, "host_node", 127, 1, 127));
    if (o.host_node == o.node[0] || o.host_node == o.node[1])
        config_fail(f, t.get("host_node"), "host_node", "must differ from the drives' node ids");
    const std::string mode = get_or<std::string>(t, f, "mode", "csp");
    if (mode != "csp" && mode != "pp") config_fail(f, t.get("mode"), "mode", "expected \"csp\" (cyclic synchronous position, SYNC) or \"pp\" (profile position)");
    o.csp = mode == "csp";
    o.rate_hz = get_or<double>(t, f, "rate_hz", 100.0, 10.0, 1000.0);
    o.counts_per_deg = seat::parse_counts_per_deg(t, f, 1000.0, 1e7);
    o.counts_offset = get_or<double>(t, f, "counts_offset", 0.0, -1e9, 1e9);
    o.heartbeat_ms = get_or<int>(t, f, "heartbeat_ms", 100, 10, 10000);
    o.consumer_timeout_ms = get_or<int>(t, f, "consumer_timeout_ms", 300, 0, 65535);
    if (o.consumer_timeout_ms && o.consumer_timeout_ms <= o.heartbeat_ms)
        config_fail(f, t.get("consumer_timeout_ms"), "consumer_timeout_ms", "must exceed heartbeat_ms (0 = no drive watchdog)");
    o.sdo_timeout_ms = get_or<int>(t, f, "sdo_timeout_ms", 100, 5, 5000);
    o.enable_timeout_ms = get_or<int>(t, f, "enable_timeout_ms", 1500, 50, 30000);
    o.lost_after_ms = get_or<int>(t, f, "lost_after_ms", 1000, 50, 60000);
    o.software_limits = get_or<bool>(t, f, "software_limits", true);
    o.homed_bit = get_or<int>(t, f, "homed_bit", 15, -1, 15);
    o.estop_bit = get_or<int>(t, f, "estop_bit", 14, -1, 15);
    o.axes = seat::parse_axes(t, f);
    o.log = get_or<std::string>(t, f, "log", "");
    o.config_inline = inline_toml(t);
    return o;
}

// The feedback (codec.h) plus what the host's control side keeps per drive.
struct Drive : DriveFeedback {
    bool fault_reset_sent = false;
    bool pp_pending = false;   // PP: new set-point raised, waiting for its acknowledge
    int32_t pp_target = 0;
};

class SeatCanopen final : public Adaptor {
public:
    SeatCanopen(const DeviceConfig& cfg, Options o) : cfg_(cfg), o_(std::move(o)) {
        scale_.per_deg = o_.counts_per_deg, scale_.offset = o_.counts_offset;
        scale_.lo = INT32_MIN, scale_.hi = INT32_MAX;
    }
    ~SeatCanopen() override { close(); }

    Capabilities capabilities() const override {
        return seat::seat_capabilities(o_.axes, o_.rate_hz,
                                       fmt::format("CiA 402 seat on {} (nodes {}, {}; {})", o_.bus, o_.node[0],
                                                   o_.node[1], o_.csp ? "CSP + SYNC" : "profile position"));
    }

    void open() override {
        close();
        bus_ = open_can_bus(o_.bus);
        open_log();
        for (Drive& d : drive_) d = Drive{};
        for (int i = 0; i < 2; ++i) send(nmt(kNmtPreOp, o_.node[i]));
        for (int i = 0; i < 2; ++i) setup(i);
        sp_ = seat::Setpoint(o_.axes);
        DeviceCommand hold; // the first target is where the seat is: enabling never jumps
        hold.op = DeviceCommand::Stop;
        sp_.apply(hold, deg(0), deg(1));
        for (int i = 0; i < 2; ++i) send(nmt(kNmtStart, o_.node[i]));
        enable();
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (!bus_) throw DeviceError("seat_canopen: run() before open()");
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        const int64_t period = int64_t(1e9 / o_.rate_hz);
        int64_t next = mono_ns(), last_tick = next, last_hb = 0;
        int silent_cycles = 0; // cycles since the last published TPDO pair
        DeviceCommand cmd;
        seat::RateEstimator rates;
        uint16_t last_emcy[2] = {0, 0};
        while (!stop.load(std::memory_order_relaxed)) {
            const int64_t now = mono_ns();
            if (now >= next) {
                while (sink.next_command(cmd)) {
                    sp_.apply(cmd, deg(0), deg(1));
                    if (cmd.op == DeviceCommand::Neutral && !both_enabled()) rearm();
                }
                sp_.tick(double(now - last_tick) * 1e-9);
                last_tick = now;
                cycle();
                if (now - last_hb >= int64_t(o_.heartbeat_ms) * 1'000'000) {
                    send(heartbeat(o_.host_node, kOperational));
                    last_hb = now;
                }
                next += period;
                if (now - next > 100'000'000) next = now + period;
                // Three cycles whose TPDOs did not come: publish what is known,
                // flagged. Counted in cycles, not time, so a replayed session
                // (TPDOs after each cycle's frames) flags the same cycles.
                if (++silent_cycles > 3) publish(sink, now, rates, true), silent_cycles = 0;
            }
            CanFrame f;
            int64_t t = 0;
            const int wait = int(std::clamp<int64_t>((next - mono_ns()) / 1'000'000, 0, 20));
            if (bus_->recv(f, wait, &t)) {
                handle(f, t);
                if (drive_[0].fresh && drive_[1].fresh) {
                    rates.update(t, deg(0), deg(1));
                    publish(sink, t, rates, false);
                    silent_cycles = 0;
                }
            }
            for (int i = 0; i < 2; ++i)
                if (drive_[i].emcy != last_emcy[i]) {
                    last_emcy[i] = drive_[i].emcy;
                    if (drive_[i].emcy)
                        sink.status(FOVEA_DEV_STREAMING, drive_[i].emcy,
                                    fmt::format("node {}: EMCY {:#06x}", o_.node[i], drive_[i].emcy));
                }
            if (stop.load(std::memory_order_relaxed)) break;
            const int64_t lim = int64_t(o_.lost_after_ms) * 1'000'000, n2 = mono_ns();
            for (int i = 0; i < 2; ++i)
                if (n2 - std::max(drive_[i].last_tpdo, drive_[i].last_heartbeat) > lim)
                    throw DeviceError(fmt::format("{}: node {}: no PDO or heartbeat for {} ms", o_.bus, o_.node[i],
                                                  o_.lost_after_ms),
                                      ETIMEDOUT);
        }
    }

    void close() noexcept override {
        if (!bus_) return;
        if (log_) log_->event("close"); // what follows is the close sequence (a replay ends here)
        try {
            for (int i = 0; i < 2; ++i) send(rpdo1(o_.node[i], {kCwShutdown, drive_[i].position}));
            if (o_.csp) send(sync());
            // A clean stop is no lost host: switch the drives' watchdog off first.
            for (int i = 0; i < 2; ++i) {
                send(sdo_download(o_.node[i], kConsumerHeartbeat, 1, 0, 4));
                await_sdo(i, kConsumerHeartbeat, 1, nullptr, false);
            }
            for (int i = 0; i < 2; ++i) send(nmt(kNmtPreOp, o_.node[i]));
        } catch (const std::exception&) { // the bus is gone already
        }
        bus_.reset();
    }

private:
    // The raw candump log (`log = "path"`), kept open across reopens.
    void open_log() {
        if (o_.log.empty()) return;
        if (!log_) {
            LogHeader h;
            h.device = "seat_canopen";
            h.fields["Name"] = "fovead recording";
            h.fields["Fovea-Config"] = o_.config_inline;
            const size_t colon = o_.bus.find(':');
            const std::string kind = o_.bus.substr(0, colon);
            try {
                log_ = std::make_unique<CandumpWriter>(o_.log, h, kind == "socketcan" ? o_.bus.substr(colon + 1) : "unix0");
            } catch (const std::exception& e) {
                throw DeviceError(e.what());
            }
        } else {
            log_->event("reopen");
        }
        bus_->set_log(log_.get());
    }

    double deg(int i) const { return drive_[i].have_position ? scale_.decode(drive_[i].position) : NAN; }

    void send(const CanFrame& f) { bus_->send(f); }

    // Waits for the SDO answer to (index, sub) from drive i, handling other
    // frames meanwhile: an upload reply when value is given (a read), else a
    // download acknowledge. Throws DeviceError on abort, an answer of the
    // other kind or timeout when must.
    bool await_sdo(int i, uint16_t index, uint8_t sub, uint32_t* value, bool must) {
        const int64_t deadline = mono_ns() + int64_t(o_.sdo_timeout_ms) * 1'000'000;
        while (mono_ns() < deadline) {
            CanFrame f;
            int64_t t = 0;
            if (!bus_->recv(f, 10, &t)) continue;
            auto s = parse_sdo(f);
            if (!s || s->node != o_.node[i] || f.id != kSdoTx + o_.node[i] || s->index != index || s->sub != sub) {
                handle(f, t);
                continue;
            }
            if (s->kind == Sdo::Abort) {
                if (!must) return false;
                throw DeviceError(fmt::format("{}: node {}: SDO {:#06x}:{:02x} aborted, code {:#010x}", o_.bus, o_.node[i],
                                              index, sub, s->value),
                                  EPROTO);
            }
            // A download acknowledge to a read carries no value (its bytes are
            // reserved), an upload reply to a write acknowledges nothing.
            if (s->kind != (value ? Sdo::UploadReply : Sdo::DownloadAck)) {
                if (!must) return false;
                throw DeviceError(fmt::format("{}: node {}: SDO {:#06x}:{:02x}: a {} answered by a {}", o_.bus,
                                              o_.node[i], index, sub, value ? "read" : "write",
                                              value ? "download acknowledge" : "upload reply"),
                                  EPROTO);
            }
            if (value) *value = s->value;
            return true;
        }
        if (!must) return false;
        throw DeviceError(fmt::format("{}: node {}: no SDO answer for {:#06x}:{:02x} within {} ms", o_.bus, o_.node[i],
                                      index, sub, o_.sdo_timeout_ms),
                          ETIMEDOUT);
    }
    void write(int i, uint16_t index, uint8_t sub, uint32_t v, int size) {
        send(sdo_download(o_.node[i], index, sub, v, size));
        await_sdo(i, index, sub, nullptr, true);
    }
    uint32_t read(int i, uint16_t index, uint8_t sub) {
        uint32_t v = 0;
        send(sdo_upload(o_.node[i], index, sub));
        await_sdo(i, index, sub, &v, true);
        return v;
    }

    void setup(int i) {
        const uint8_t n = o_.node[i];
        // Supported drive modes (0x6502): bit (mode - 1). A drive without the
        // object is taken at its word; one that lacks the mode is refused.
        uint32_t modes = 0;
        send(sdo_upload(n, 0x6502, 0));
        if (await_sdo(i, 0x6502, 0, &modes, false)) {
            const int m = o_.csp ? kModeCSP : kModePP;
            if (!(modes & (1u << (m - 1))))
                throw DeviceError(fmt::format("{}: node {}: the drive does not support {} (0x6502 = {:#x})", o_.bus, n,
                                              o_.csp ? "cyclic synchronous position" : "profile position", modes),
                                  ENOTSUP);
        }
        write(i, kProducerHeartbeat, 0, uint32_t(o_.heartbeat_ms), 2);
        write(i, kConsumerHeartbeat, 1, (uint32_t(o_.host_node) << 16) | uint32_t(o_.consumer_timeout_ms), 4);
        write(i, kModesOfOperation, 0, uint8_t(o_.csp ? kModeCSP : kModePP), 1);
        if (o_.csp) {
            write(i, kInterpolationPeriod, 1, uint32_t(std::lround(1000.0 / o_.rate_hz)), 1);
            write(i, kInterpolationPeriod, 2, uint8_t(int8_t(-3)), 1); // milliseconds
        }
        if (o_.software_limits) {
            int64_t a = scale_.encode(o_.axes[i].min), b = scale_.encode(o_.axes[i].max);
            if (a > b) std::swap(a, b); // a negative counts_per_deg turns the axis round
            write(i, kSoftwareLimit, 1, uint32_t(int32_t(a)), 4);
            write(i, kSoftwareLimit, 2, uint32_t(int32_t(b)), 4);
        }
        const uint8_t tt = o_.csp ? 1 : 255; // every SYNC / on change
        write(i, kRpdo1Comm, 1, 0x80000000u | (kRpdo1 + n), 4);
        write(i, kRpdo1Map, 0, 0, 1);
        write(i, kRpdo1Map, 1, 0x60400010u, 4);
        write(i, kRpdo1Map, 2, 0x607A0020u, 4);
        write(i, kRpdo1Map, 0, 2, 1);
        write(i, kRpdo1Comm, 2, tt, 1);
        write(i, kRpdo1Comm, 1, kRpdo1 + n, 4);
        write(i, kTpdo1Comm, 1, 0x80000000u | (kTpdo1 + n), 4);
        write(i, kTpdo1Map, 0, 0, 1);
        write(i, kTpdo1Map, 1, 0x60410010u, 4);
        write(i, kTpdo1Map, 2, 0x60640020u, 4);
        write(i, kTpdo1Map, 0, 2, 1);
        write(i, kTpdo1Comm, 2, tt, 1);
        if (!o_.csp) write(i, kTpdo1Comm, 5, uint32_t(std::lround(1000.0 / o_.rate_hz)), 2); // event timer
        write(i, kTpdo1Comm, 1, kTpdo1 + n, 4);
        drive_[i].position = int32_t(read(i, kPositionActual, 0));
        drive_[i].have_position = true;
        drive_[i].statusword = uint16_t(read(i, kStatusword, 0));
        drive_[i].state = decode_statusword(drive_[i].statusword);
        drive_[i].last_heartbeat = mono_ns();
    }

    void enable() {
        const int64_t deadline = mono_ns() + int64_t(o_.enable_timeout_ms) * 1'000'000;
        int64_t next = mono_ns();
        while (drive_[0].state != State402::OperationEnabled || drive_[1].state != State402::OperationEnabled) {
            if (mono_ns() > deadline)
                throw DeviceError(fmt::format("{}: drives not enabled within {} ms: node {} {}, node {} {}", o_.bus,
                                              o_.enable_timeout_ms, o_.node[0], state_name(drive_[0].state), o_.node[1],
                                              state_name(drive_[1].state)),
                                  ETIMEDOUT);
            if (mono_ns() >= next) {
                for (Drive& d : drive_) d.fault_reset_sent = false; // open() resets faults: a new session
                cycle_toward_enabled();
                send(heartbeat(o_.host_node, kOperational));
                next = mono_ns() + 10'000'000;
            }
            CanFrame f;
            int64_t t = 0;
            if (bus_->recv(f, 5, &t)) handle(f, t);
        }
    }

    void cycle_toward_enabled() {
        for (int i = 0; i < 2; ++i) {
            Drive& d = drive_[i];
            const uint16_t cw = controlword_toward_enabled(d.state, d.fault_reset_sent);
            d.fault_reset_sent = cw == kCwFaultReset;
            send(rpdo1(o_.node[i], {cw, int32_t(scale_.encode(i == 0 ? sp_.pitch() : sp_.roll()))}));
        }
        if (o_.csp) send(sync()); // PP: the drives answer on their event timer
    }

    bool both_enabled() const {
        return drive_[0].state == State402::OperationEnabled && drive_[1].state == State402::OperationEnabled;
    }

    // After a fault, an e-stop or any drop out of Operation enabled the
    // drives stay down (a released e-stop must not restart the seat by
    // itself); a Neutral command re-arms them, holding where they stand.
    void rearm() {
        rearm_ = true;
        for (Drive& d : drive_) d.fault_reset_sent = false;
        DeviceCommand hold;
        hold.op = DeviceCommand::Stop;
        hold.seq = sp_.seq();
        sp_.apply(hold, deg(0), deg(1));
    }

    // One control cycle: each drive's RPDO, then SYNC.
    void cycle() {
        if (rearm_ && both_enabled()) rearm_ = false;
        for (int i = 0; i < 2; ++i) {
            Drive& d = drive_[i];
            const int32_t target = int32_t(scale_.encode(i == 0 ? sp_.pitch() : sp_.roll()));
            uint16_t cw = kCwEnableOperation;
            if (d.state != State402::OperationEnabled && rearm_) {
                cw = controlword_toward_enabled(d.state, d.fault_reset_sent);
                d.fault_reset_sent = cw == kCwFaultReset;
            } else if (d.state != State402::OperationEnabled) {
                // Latched: quick stop stays quick stop, anything else stays off
                // (0 also prepares the fault-reset edge).
                cw = d.state == State402::QuickStopActive ? kCwQuickStop : 0x0000;
            } else if (!o_.csp) {
                if (!d.pp_pending && target != d.pp_target) {
                    d.pp_pending = true, d.pp_target = target;
                    cw |= kCwNewSetpoint | kCwChangeImmediately;
                } else if (d.pp_pending && (d.statusword & kSwSetpointAck)) {
                    d.pp_pending = false; // acknowledged: drop bit 4 for the next edge
                } else if (d.pp_pending) {
                    cw |= kCwNewSetpoint | kCwChangeImmediately;
                }
                send(rpdo1(o_.node[i], {cw, d.pp_target}));
                continue;
            }
            send(rpdo1(o_.node[i], {cw, target}));
        }
        if (o_.csp) send(sync());
    }

    void handle(const CanFrame& f, int64_t t) {
        // Anything not the drives' (other nodes, stray SDO answers) is not ours.
        for (int i = 0; i < 2; ++i)
            if (take_frame(drive_[i], o_.node[i], f, t)) return;
    }

    void publish(SampleSink& sink, int64_t t, const seat::RateEstimator& r, bool missing) {
        fovea_seat_state s = seat::blank_state(cfg_.device_id);
        s.h.t_host_ns = t;
        if (!missing) {
            s.pitch_deg = float(deg(0)), s.roll_deg = float(deg(1));
            s.pitch_rate_dps = float(r.pitch_rate()), s.roll_rate_dps = float(r.roll_rate());
            if (r.moving()) s.flags |= FOVEA_SEAT_MOVING;
        } else {
            s.flags |= FOVEA_SEAT_COMM_LOSS;
        }
        const DriveFeedback fb[2] = {drive_[0], drive_[1]};
        const SeatStatus st = seat_status(fb, o_.homed_bit, o_.estop_bit);
        s.flags |= st.flags;
        s.fault_code = st.fault_code;
        sp_.fill(s);
        for (Drive& d : drive_) d.fresh = false;
        sink.publish(0, &s);
    }

    DeviceConfig cfg_;
    Options o_;
    seat::LinearScale scale_;
    std::unique_ptr<CandumpWriter> log_; // before bus_: the bus points at it
    std::unique_ptr<CanBus> bus_;
    std::array<Drive, 2> drive_;
    seat::Setpoint sp_{o_.axes};
    bool rearm_ = false; // a Neutral command asked to bring the drives back up
};

} // namespace

std::unique_ptr<Adaptor> make_seat_canopen(const DeviceConfig& cfg) {
    return std::make_unique<SeatCanopen>(cfg, parse(cfg));
}

} // namespace fovea

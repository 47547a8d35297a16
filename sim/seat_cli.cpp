#include "seat_cli.h"

#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "foundation/clock.h"
#include "fovea_seat.h"
#include "harness.h"
#include "seat_canopen_emulator.h"
#include "seat_modbus_emulator.h"
#include "seat_serial_emulator.h"
#include "traffic_tee.h"
#include "adaptor_util.h"

namespace fovea::sim {

struct SeatCli::Impl {
    CLI::App* seat = nullptr;
    CLI::App* drive = nullptr;
    std::string transport = "serial";
    SeatEmuOptions emu;
    std::string link, host = "127.0.0.1", format = "binary";
    int port = 0, slave = 1, node = 1, bits = 16;
    double scale_min = -60, scale_max = 60;
    SeatSerialEmuOptions serial;
    std::string bus;
    std::string adaptor, adaptor_log;
    // drive
    std::string drive_adaptor;
    std::vector<std::string> script;
    double drive_seconds = 1;
};

SeatCli::SeatCli(CLI::App& app) : p_(std::make_unique<Impl>()) {
    Impl& p = *p_;
    auto* s = p.seat = app.add_subcommand("seat", "motion seat (pneumatic model) on serial, Modbus RTU/TCP or CANopen");
    s->add_option("--transport", p.transport, "serial | modbus-rtu | modbus-tcp | canopen")
        ->check(CLI::IsMember({"serial", "modbus-rtu", "modbus-tcp", "canopen"}));
    s->add_option("--link", p.link, "serial, modbus-rtu: symlink to the pty slave");
    s->add_option("--host", p.host, "modbus-tcp: listen address");
    s->add_option("--port", p.port, "modbus-tcp: port (0 = a free one, printed)");
    s->add_option("--slave", p.slave, "modbus: slave / unit id");
    s->add_option("--bus", p.bus, "canopen: unix:PATH (the test bus; default a temp path) or socketcan:IFACE");
    s->add_option("--node", p.node, "canopen: node id of the pitch drive (roll = node + 1)");
    s->add_option("--rate", p.emu.rate_hz, "model ticks (and serial feedback frames) per second");
    s->add_option("--seconds", p.emu.duration_s, "stop after this long (0 = until signalled)");
    s->add_option("--truth", p.emu.truth_path, "ground-truth JSONL (default LINK.truth.jsonl for a pty)");
    s->add_option("--seed", p.emu.seed, "fault randomness seed");
    // serial strings
    s->add_option("--output", p.serial.output, "serial: the host's output string (SimTools tokens)");
    s->add_option("--start", p.serial.start, "serial: start string");
    s->add_option("--stop", p.serial.stop, "serial: stop string");
    s->add_option("--feedback", p.serial.feedback, "serial: the seat's feedback string (<Axis1a> <Axis2a> <Status> <Fault>)");
    s->add_option("--bits", p.bits, "serial: bits per axis value (8..16)");
    s->add_option("--format", p.format, "serial: binary | decimal | hex");
    s->add_option("--scale-min", p.scale_min, "serial: degrees at code 0");
    s->add_option("--scale-max", p.scale_max, "serial: degrees at the top code");
    // model
    SeatModelParams& m = p.emu.model;
    s->add_option("--tau", m.tau_s, "position-loop lag, s");
    s->add_option("--max-rate", m.max_rate_dps, "rate saturation, deg/s");
    s->add_option("--deadband", m.deadband_deg, "valve deadband, deg");
    s->add_option("--supply-bar", m.supply_bar, "supply pressure, bar");
    s->add_option("--full-supply-bar", m.full_supply_bar, "pressure that reaches the full range and rate");
    s->add_option("--range", m.range_deg, "mechanical range at full supply, deg");
    s->add_option("--overshoot", m.overshoot, "step overshoot fraction (0 = first-order lag)");
    s->add_option("--limit-switch-deg", m.limit_switch_deg, "a limit switch trips at this |angle| (0 = none)");
    // faults
    SeatFaults& f = p.emu.faults;
    s->add_option("--stall-at", f.stall_at_s, "the cylinders stick at S seconds ...");
    s->add_option("--stall-ms", f.stall_ms, "... for this long (0 = for good)");
    s->add_option("--comm-loss-at", f.comm_loss_at_s, "neither read nor answer from S seconds ...");
    s->add_option("--comm-loss-ms", f.comm_loss_ms, "... for this long");
    s->add_option("--estop-at", f.estop_at_s, "e-stop pressed at S seconds ...");
    s->add_option("--estop-ms", f.estop_ms, "... and released after this long (0 = for good)");
    s->add_option("--fault-at", f.fault_at_s, "drive fault at S seconds ...");
    s->add_option("--fault-code", f.fault_code, "... with this code");
    s->add_option("--reply-delay-ms", f.reply_delay_ms, "answer every request this late");
    s->add_option("--drop-every", f.drop_every, "no answer to every Nth request / feedback frame");
    s->add_option("--garbage-every", f.garbage_every_s, "garbage instead of an answer this often, s");
    s->add_option("--garbage-start", f.garbage_start, "random bytes before the first answer");
    s->add_option("--device-watchdog-ms", f.device_watchdog_ms, "serial, canopen: no host frame this long -> neutral");
    s->add_option("--adaptor", p.adaptor, "also run this seat driver (inline TOML table) against the emulator");
    s->add_option("--at", p.script, "with --adaptor: T:move P R | T:neutral | T:stop | T:release for it (seconds from start)");
    s->add_option("--adaptor-log", p.adaptor_log, "... and record its raw traffic into this device log (serial and canopen: the driver's log key; modbus: through a logging tee)");

    auto* d = p.drive = app.add_subcommand("drive", "run a seat driver against a seat with a command script; "
                                                    "print its seat.state as JSON lines");
    d->add_option("--adaptor", p.drive_adaptor, "the [[device]] table, inline TOML")->required();
    d->add_option("--at", p.script, "T:move P R | T:neutral | T:stop | T:release (seconds from start), repeatable");
    d->add_option("--seconds", p.drive_seconds, "run this long");
}

SeatCli::~SeatCli() = default;

bool SeatCli::parsed() const { return p_->seat->parsed() || p_->drive->parsed(); }

namespace {

struct Step {
    double t;
    DeviceCommand c;
};

std::vector<Step> parse_script(const std::vector<std::string>& lines) {
    std::vector<Step> out;
    uint64_t seq = 0;
    for (const std::string& l : lines) {
        const size_t colon = l.find(':');
        if (colon == std::string::npos) throw std::runtime_error("--at '" + l + "': expected T:COMMAND");
        Step s{std::stod(l.substr(0, colon)), {}};
        std::istringstream in(l.substr(colon + 1));
        std::string op;
        in >> op;
        if (op == "move") {
            s.c.op = DeviceCommand::SetTarget;
            s.c.axis_count = 2;
            if (!(in >> s.c.target[0] >> s.c.target[1])) throw std::runtime_error("--at '" + l + "': move P R");
        } else if (op == "neutral") s.c.op = DeviceCommand::Neutral;
        else if (op == "stop") s.c.op = DeviceCommand::Stop;
        else if (op == "release") s.c.op = DeviceCommand::Release;
        else throw std::runtime_error("--at '" + l + "': unknown command '" + op + "'");
        s.c.seq = ++seq;
        out.push_back(s);
    }
    std::stable_sort(out.begin(), out.end(), [](const Step& a, const Step& b) { return a.t < b.t; });
    return out;
}

// Feeds a command script to the in-process adaptor's sink, by time from now.
std::thread script_thread(const std::vector<std::string>& lines, JsonSink& sink, const std::atomic<bool>& stop) {
    if (lines.empty()) return {};
    return std::thread([steps = parse_script(lines), &sink, &stop] {
        const int64_t t0 = mono_ns();
        for (const Step& st : steps) {
            while (!stop && mono_ns() - t0 < int64_t(st.t * 1e9)) sleep_for_ns(2'000'000);
            if (stop) return;
            sink.push_command(st.c);
        }
    });
}

int drive(SeatCli::Impl& p, const std::atomic<bool>& gstop) {
    auto a = std::shared_ptr<Adaptor>(make_adaptor(p.drive_adaptor));
    std::vector<Step> script = parse_script(p.script);
    JsonSink sink;
    sink.record_lines = false;
    std::mutex out_m;
    sink.on_seat = [&](const fovea_seat_state& s) {
        std::lock_guard<std::mutex> l(out_m);
        std::printf("{\"t_ns\":%lld,%s\n", (long long)s.h.t_host_ns, seat_json(s, true).c_str() + 1);
    };
    std::atomic<bool> stop{false};
    std::thread th([&] { run_with_retry(*a, sink, stop); });
    const int64_t t0 = mono_ns();
    size_t k = 0;
    while (!gstop && mono_ns() - t0 < int64_t(p.drive_seconds * 1e9)) {
        const double t = double(mono_ns() - t0) * 1e-9;
        while (k < script.size() && script[k].t <= t) sink.push_command(script[k++].c);
        sleep_for_ns(2'000'000);
    }
    stop = true;
    th.join();
    std::fflush(stdout);
    for (const std::string& l : sink.lines()) std::fprintf(stderr, "%s\n", l.c_str()); // status lines
    return 0;
}

// Runs --adaptor against the emulator in-process (smoke runs, fixture capture).
std::thread adaptor_thread(const SeatCli::Impl& p, const std::string& key, const std::string& value, int64_t port,
                           std::atomic<bool>& stop, JsonSink& sink) {
    if (p.adaptor.empty()) return {};
    toml::table t;
    make_adaptor(p.adaptor, {}, &t);
    if (!key.empty()) t.insert_or_assign(key, value);
    if (port) t.insert_or_assign("port", port);
    // Modbus has no log key (libmodbus owns the line): a TrafficTee records it.
    if (!p.adaptor_log.empty() && p.transport.rfind("modbus", 0) != 0) t.insert_or_assign("log", p.adaptor_log);
    auto a = std::shared_ptr<Adaptor>(make_adaptor(t));
    return std::thread([a, &stop, &sink] { run_with_retry(*a, sink, stop); });
}

template <typename E>
int serve(E& e, const SeatCli::Impl& p, const std::string& key, const std::string& value, int64_t port,
          const std::atomic<bool>& gstop) {
    JsonSink sink;
    sink.record_lines = false;
    std::atomic<bool> astop{false};
    auto th = adaptor_thread(p, key, value, port, astop, sink);
    auto sc = script_thread(p.script, sink, astop);
    e.run(gstop);
    astop = true;
    if (sc.joinable()) sc.join();
    if (th.joinable()) th.join();
    std::cerr << fmt::format("fovea-sim seat: {} host requests, adaptor published {}\n", e.requests(), sink.published());
    return 0;
}

// Modbus with --adaptor-log: the driver talks to the emulator through a
// TrafficTee that writes the device log. At the end the log is closed after
// a whole read reply (the driver has just published), then the driver
// stops, then the emulator: the log replays to exactly what was published.
int record_modbus(SeatCli::Impl& p, const std::atomic<bool>& gstop) {
    if (p.adaptor.empty()) throw std::runtime_error("--adaptor-log needs --adaptor");
    SeatModbusEmuOptions o;
    o.seat = p.emu;
    o.seat.duration_s = 0; // this function ends the run
    o.tcp = p.transport == "modbus-tcp";
    o.link = p.link, o.host = p.host, o.port = p.port, o.slave = p.slave;
    SeatModbusEmulator e(o);
    e.start();
    toml::table t;
    make_adaptor(p.adaptor, {}, &t);
    TeeOptions to;
    to.tcp = o.tcp;
    to.device = o.tcp ? fmt::format("127.0.0.1:{}", e.port()) : e.path();
    if (!o.tcp) to.link = p.adaptor_log + ".tty";
    TrafficTee tap(to);
    tap.start();
    // The driver runs against the tee's end; the header records that table.
    if (o.tcp) t.insert_or_assign("host", "127.0.0.1"), t.insert_or_assign("port", int64_t(tap.port()));
    else t.insert_or_assign("path", tap.path());
    LogHeader h;
    h.device = "seat_modbus";
    h.transport = o.tcp ? "tcp" : "serial";
    if (!o.tcp) h.settings["baud"] = std::to_string(t["baud"].value_or(int64_t(115200)));
    h.fields["Name"] = "fovea-sim seat recording";
    h.fields["Source"] = "fovea-sim seat --transport " + p.transport + " (emulator traffic through the tee, not hardware)";
    h.fields["Fovea-Config"] = inline_toml(t);
    tap.open_log(p.adaptor_log, h);
    std::atomic<bool> estop{false}, tstop{false}, astop{false};
    std::thread et([&] { e.run(estop); });
    std::thread tt([&] { tap.run(tstop); });
    JsonSink sink;
    sink.record_lines = false;
    // The record the log's last reply completes is the last: stop the driver
    // there, before another transaction the log does not have.
    sink.on_seat = [&](const fovea_seat_state&) {
        if (tap.ended()) astop = true;
    };
    auto a = std::shared_ptr<Adaptor>(make_adaptor(t));
    std::thread at([&] { run_with_retry(*a, sink, astop); });
    auto sc = script_thread(p.script, sink, astop);
    std::cout << (o.tcp ? fmt::format("tcp 127.0.0.1:{}", tap.port()) : tap.path()) << std::endl;
    const int64_t t0 = mono_ns();
    while (!gstop && (p.emu.duration_s <= 0 || mono_ns() - t0 < int64_t(p.emu.duration_s * 1e9))) sleep_for_ns(5'000'000);
    tap.end_after([tcp = o.tcp](std::span<const uint8_t> c) { return modbus_read_reply(c, tcp); });
    for (int i = 0; i < 400 && !tap.ended(); ++i) sleep_for_ns(5'000'000);
    astop = true;
    if (sc.joinable()) sc.join();
    at.join();
    tstop = true;
    tt.join();
    estop = true;
    et.join();
    std::cerr << fmt::format("fovea-sim seat: {} host requests, adaptor published {}, log {}\n", e.requests(),
                             sink.published(), tap.ended() ? "ends after a read reply" : "NOT cut at a read reply");
    return tap.ended() ? 0 : 1;
}

} // namespace

int SeatCli::run(const std::atomic<bool>& stop) {
    Impl& p = *p_;
    if (p.drive->parsed()) return drive(p, stop);
    if (p.emu.truth_path.empty() && !p.link.empty()) p.emu.truth_path = p.link + ".truth.jsonl";
    if (p.transport == "serial") {
        p.serial.seat = p.emu;
        p.serial.link = p.link;
        p.serial.enc.scale = {p.scale_min, p.scale_max, p.bits};
        if (!seat_serial::parse_format(p.format, p.serial.enc.format)) throw std::runtime_error("--format: binary, decimal or hex");
        if (p.bits < 8 || p.bits > 16) throw std::runtime_error("--bits: 8..16");
        SeatSerialEmulator e(p.serial);
        e.start();
        std::cout << e.path() << std::endl;
        return serve(e, p, "path", e.path(), 0, stop);
    }
    if ((p.transport == "modbus-rtu" || p.transport == "modbus-tcp") && !p.adaptor_log.empty()) return record_modbus(p, stop);
    if (p.transport == "modbus-rtu" || p.transport == "modbus-tcp") {
        SeatModbusEmuOptions o;
        o.seat = p.emu;
        o.tcp = p.transport == "modbus-tcp";
        o.link = p.link, o.host = p.host, o.port = p.port, o.slave = p.slave;
        SeatModbusEmulator e(o);
        e.start();
        if (o.tcp) std::cout << "tcp " << o.host << ":" << e.port() << std::endl;
        else std::cout << e.path() << std::endl;
        return o.tcp ? serve(e, p, "", "", e.port(), stop) : serve(e, p, "path", e.path(), 0, stop);
    }
    SeatCanopenEmuOptions o;
    o.seat = p.emu;
    o.bus = p.bus.empty() ? fmt::format("unix:/tmp/fovea-seat-can-{}.sock", getpid()) : p.bus;
    o.node = p.node;
    SeatCanopenEmulator e(o);
    e.start();
    std::cout << "can " << o.bus << std::endl;
    return serve(e, p, "bus", o.bus, 0, stop);
}

} // namespace fovea::sim

// fovea-sim: device emulators (iscan, fob, smi, hid, seat), `replay LOG`, `regress LOG`
// (replay through the adaptor, compare with .chk) and `decode` (the same
// function as `fovea decode`). Emulators print the pty path or UDP port on
// stdout's first line, then run until SIGINT/SIGTERM or --seconds.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "decode.h"
#include "fob_emulator.h"
#include "harness.h"
#include "hid/hid.h"
#include "hid/hid_log.h"
#include "hid_emulator.h"
#include "iscan/codec.h"
#include "iscan_emulator.h"
#include "foundation/clock.h"
#include "canopen/candump_log.h"
#include "can_replay.h"
#include "replay.h"
#include "seat_cli.h"
#include "smi_emulator.h"

using namespace fovea;
using namespace fovea::sim;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

void add_faults(CLI::App* c, Faults& f) {
    c->add_option("--garbage-start", f.garbage_start, "random bytes before the first record");
    c->add_option("--garbage-every", f.garbage_every_s, "a burst of garbage every S seconds");
    c->add_option("--drop-every", f.drop_every, "drop a byte (datagram) every N records");
    c->add_option("--stall-at", f.stall_at_s, "go silent at S seconds ...");
    c->add_option("--stall-ms", f.stall_ms, "... for this many ms");
    c->add_option("--disconnect-at", f.disconnect_at_s, "hang up at S seconds ...");
    c->add_option("--reconnect-ms", f.reconnect_ms, "... and come back after this many ms");
    c->add_flag("--wrong-baud", f.wrong_baud, "garble every byte as at a mismatched baud");
    c->add_option("--error-code", f.error_code, "answer this device error code (Flock)");
}

// Scripted scene: targets at known screen positions and depths, in a TOML
// file: targets = [{x = 0.25, y = 0.5, depth_m = 0.65, dwell_ms = 500}, ...]
// (x, y normalised; depth 0 = the screen plane). Without one, the observer
// runs its random scanpath.
void load_scene(const std::string& path, ObserverParams& p) {
    if (path.empty()) return;
    toml::table t = toml::parse_file(path);
    const toml::array* a = t["targets"].as_array();
    if (!a || a->empty()) throw std::runtime_error(path + ": needs targets = [{x=.., y=.., depth_m=.., dwell_ms=..}, ...]");
    for (const toml::node& n : *a) {
        const toml::table* e = n.as_table();
        if (!e) throw std::runtime_error(path + ": each target is an inline table");
        Target g;
        g.x_norm = (*e)["x"].value_or(0.5);
        g.y_norm = (*e)["y"].value_or(0.5);
        g.depth_m = (*e)["depth_m"].value_or(0.0);
        g.dwell_ms = std::max(1.0, (*e)["dwell_ms"].value_or(500.0));
        p.script.push_back(g);
    }
    p.mode = ObserverParams::Mode::Scripted;
}

struct SceneOpts {
    std::string file;
    double blink_rate = -1;
    uint64_t seed = 0;
};

void add_scene(CLI::App* c, SceneOpts& s) {
    c->add_option("--scene", s.file, "TOML file with targets = [{x, y, depth_m, dwell_ms}, ...]");
    c->add_option("--blink-rate", s.blink_rate, "blinks per second (random scanpath)");
    c->add_option("--observer-seed", s.seed, "observer model seed");
}

void apply_scene(const SceneOpts& s, ObserverParams& p) {
    load_scene(s.file, p);
    if (s.blink_rate >= 0) p.blink_rate_hz = s.blink_rate;
    if (s.seed) p.seed = s.seed;
}

void add_serial(CLI::App* c, SerialEmuOptions& s) {
    c->add_option("--link", s.link, "symlink to the pty slave (stable across reconnects)");
    c->add_option("--baud", s.baud, "wire pacing: 10 bits per byte at this rate");
    c->add_option("--rate", s.rate_hz, "records per second");
    c->add_option("--seconds", s.duration_s, "stop after this long (0 = until signalled)");
    c->add_option("--truth", s.truth_path, "ground-truth JSONL (default LINK.truth.jsonl)");
    c->add_option("--seed", s.seed, "noise seed");
    c->add_option("--noise", s.noise, "device noise (px for ISCAN, inches for the Flock)");
    c->add_option("--latency-ms", s.latency_ms, "device-internal latency");
    add_faults(c, s.faults);
}

struct Capture {
    std::string config, log;
};

void add_capture(CLI::App* c, Capture& k) {
    c->add_option("--adaptor", k.config, "also run this adaptor (inline TOML table) against the emulator");
    c->add_option("--adaptor-log", k.log, "... and record its raw traffic into this device log");
}

// Runs an adaptor in-process against the emulator (fixture capture, smoke runs).
std::thread adaptor_thread(const Capture& k, const std::string& path, uint16_t cmd_port, uint16_t data_port,
                           std::atomic<bool>& stop, JsonSink& sink) {
    if (k.config.empty()) return {};
    toml::table t;
    make_adaptor(k.config, {}, &t); // validates
    if (!path.empty()) t.insert_or_assign("path", path);
    if (cmd_port) t.insert_or_assign("command_port", int64_t(cmd_port)), t.insert_or_assign("data_port", int64_t(data_port));
    if (!k.log.empty()) t.insert_or_assign("log", k.log);
    auto a = std::shared_ptr<Adaptor>(make_adaptor(t));
    return std::thread([a, &stop, &sink] { run_with_retry(*a, sink, stop); });
}

// A non-owning handle on one HID device, so an adaptor's re-open after a
// logged unplug continues the same log (or emulator).
struct HidHandle final : hid::HidDevice {
    hid::HidDevice& d;
    explicit HidHandle(hid::HidDevice& x) : d(x) {}
    std::vector<uint8_t> report_descriptor() override { return d.report_descriptor(); }
    size_t read_input(std::span<uint8_t> b, int t, int64_t* ts) override { return d.read_input(b, t, ts); }
    size_t get_feature(uint8_t id, std::span<uint8_t> b) override { return d.get_feature(id, b); }
    bool set_feature(std::span<const uint8_t> r) override { return d.set_feature(r); }
    std::string describe() const override { return d.describe(); }
};

std::unique_ptr<Adaptor> hid_adaptor(const toml::table& t, HidOpener opener) {
    static thread_local toml::table keep;
    keep = t;
    DeviceConfig cfg;
    cfg.name = "hid";
    cfg.driver = "hid";
    cfg.table = &keep;
    cfg.source = "<inline>";
    return make_hid_with(cfg, std::move(opener));
}

// HID logs replay behind the adaptor's transport seam (no uhid here).
std::vector<std::string> regress_hid(const std::string& log) {
    hid::LogHidDevice dev(log);
    auto it = dev.header().fields.find("Fovea-Config");
    toml::table t;
    if (it != dev.header().fields.end()) make_adaptor(it->second, {}, &t); // parse only
    t.erase("log");
    t.erase("usb");
    t.insert_or_assign("driver", "hid");
    auto a = hid_adaptor(t, [&dev] { return std::make_unique<HidHandle>(dev); });
    JsonSink sink;
    std::atomic<bool> stop{false};
    std::thread watcher([&] {
        while (!dev.finished() && !g_stop) sleep_for_ns(10'000'000);
        sleep_for_ns(100'000'000);
        stop = true;
    });
    run_with_retry(*a, sink, stop);
    watcher.join();
    return sink.lines();
}

// The adaptor's table from a log's "# Fovea-Config:" line, without its log key.
toml::table logged_config(const LogHeader& h, const std::string& log) {
    auto it = h.fields.find("Fovea-Config");
    if (it == h.fields.end()) throw std::runtime_error(log + ": no '# Fovea-Config:' header: cannot build the adaptor");
    toml::table t;
    make_adaptor(it->second, {}, &t);
    t.erase("log");
    return t;
}

// Request -> reply drivers whose library reads the line itself (libmodbus)
// or that time their set-up (CANopen SDO) wait for a replayed answer at
// least this long: in a replay a late answer is the loaded host's
// scheduling, never the device's (what the device did not answer, the log
// does not have). The cases carry no late-but-present replies.
void widen_reply_timeouts(toml::table& t) {
    auto at_least = [&](const char* key, int64_t dflt, int64_t floor) {
        t.insert_or_assign(key, std::max(t[key].value_or(dflt), floor));
    };
    const std::string drv = t["driver"].value_or(std::string());
    if (drv == "seat_modbus") {
        // The same number of unanswered requests still makes the device lost.
        const int64_t was = t["timeout_ms"].value_or(int64_t(40));
        at_least("timeout_ms", 40, 1000);
        const int64_t k = std::max<int64_t>(1, (t["timeout_ms"].value_or(was) + was - 1) / was);
        t.insert_or_assign("lost_after_ms", std::min<int64_t>(60000, t["lost_after_ms"].value_or(int64_t(3000)) * k));
    }
    if (drv == "seat_canopen") at_least("sdo_timeout_ms", 100, 1000);
}

// CAN logs (candump format) replay on a Unix test bus, the drives' side
// played by CanReplayer (can_replay.h).
std::vector<std::string> regress_can(const std::string& log) {
    const std::string bus = fmt::format("unix:/tmp/fovea-regress-{}-{}.can", getpid(), mono_ns() % 100000);
    toml::table t = logged_config(seat_canopen::read_candump_log(log).header, log);
    widen_reply_timeouts(t);
    const int host_node = int(t["host_node"].value_or(int64_t(127)));
    const int cycle = t["mode"].value_or(std::string("csp")) == "pp" ? 2 : 3;
    CanReplayer rp(log, bus, host_node, cycle);
    t.insert_or_assign("bus", bus);
    auto a = make_adaptor(t);
    rp.start();
    std::atomic<bool> rstop{false}, astop{false};
    std::thread th([&] { rp.run(rstop); });
    JsonSink sink;
    sink.redact = {bus.substr(5)};
    // The record the last logged TPDO completes is the recording's last: stop
    // the driver in the same breath (its loop checks the flag next).
    sink.on_seat = [&](const fovea_seat_state&) {
        if (rp.last_sent()) astop = true;
    };
    std::thread watcher([&] {
        while (!rp.delivered() && !g_stop) sleep_for_ns(2'000'000);
        astop = true;
    });
    run_with_retry(*a, sink, astop);
    watcher.join();
    rstop = true;
    th.join();
    return sink.lines();
}

int regress(const std::string& log, const std::string& chk, bool update, double speed) {
    std::vector<std::string> got;
    if (seat_canopen::looks_like_candump(log)) {
        got = regress_can(log);
    } else {
    LogHeader lh = DeviceLogReader(log).header();
    if (lh.transport == "hid") {
        got = regress_hid(log);
    } else {
    ReplayOptions ro;
    ro.log = log;
    ro.speed = speed;
    ro.link = fmt::format("/tmp/fovea-regress-{}-{}.tty", getpid(), mono_ns() % 100000);
    ro.command_port = lh.transport == "tcp" ? 0 : free_udp_port();
    ro.data_port = free_udp_port();
    toml::table t = logged_config(lh, log);
    widen_reply_timeouts(t);
    // The decoder sees the logged chunks and times where the adaptor reads
    // through a ByteStream; libmodbus reads the line itself.
    ReplayClock clock;
    const bool clocked = lh.transport == "serial" && t["driver"].value_or(std::string()) != "seat_modbus";
    if (clocked) ro.clock = &clock;
    Replayer rp(ro);
    rp.start();
    if (lh.transport == "serial") t.insert_or_assign("path", ro.link);
    else if (lh.transport == "tcp") {
        t.insert_or_assign("host", "127.0.0.1");
        t.insert_or_assign("port", int64_t(rp.tcp_port()));
    } else {
        t.insert_or_assign("host", "127.0.0.1");
        t.insert_or_assign("command_port", int64_t(ro.command_port));
        t.insert_or_assign("data_port", int64_t(ro.data_port));
    }
    auto a = make_adaptor(t, {}, [&clock](std::unique_ptr<ByteStream> s) { return clock.wrap(std::move(s)); });
    std::atomic<bool> rstop{false}, astop{false};
    std::thread th([&] { rp.run(rstop); });
    JsonSink sink;
    sink.redact = {ro.link, fmt::format("127.0.0.1:{}", rp.tcp_port())};
    if (!clocked && lh.transport != "udp")
        // Modbus: the log ends on a read reply; the record it completes is the
        // recording's last, so stop the driver in the same breath.
        sink.on_seat = [&](const fovea_seat_state&) {
            if (rp.last_sent()) astop = true;
        };
    std::thread watcher([&] {
        // The recording ended when the host had read the last logged bytes:
        // stop the adaptor as soon as it has them (serial), or when the
        // replay is over (udp), before an end-of-log silence timeout.
        while (!rp.finished() && !rp.delivered() && !g_stop) sleep_for_ns(2'000'000);
        astop = true;
    });
    run_with_retry(*a, sink, astop);
    watcher.join();
    rstop = true;
    th.join();
    got = sink.lines();
    }
    }
    if (update || chk.empty()) {
        std::ofstream out(update ? chk : "/dev/stdout");
        for (auto& l : got) out << l << '\n';
        return 0;
    }
    std::ifstream in(chk);
    if (!in) {
        std::cerr << chk << ": cannot read\n";
        return 2;
    }
    std::vector<std::string> want;
    for (std::string l; std::getline(in, l);) want.push_back(l);
    // Exact: a serial replay hands the adaptor the logged chunks with their
    // logged times (ReplayClock), so the output is a function of the log.
    int diffs = 0;
    size_t n = std::max(got.size(), want.size());
    for (size_t i = 0; i < n; ++i) {
        const std::string g = i < got.size() ? got[i] : "<missing>", w = i < want.size() ? want[i] : "<missing>";
        if (g != w && diffs++ < 10) std::cerr << fmt::format("line {}:\n  want {}\n  got  {}\n", i + 1, w, g);
    }
    if (diffs) {
        std::cerr << fmt::format("{}: {} differences (got {} lines, want {})\n", log, diffs, got.size(), want.size());
        return 1;
    }
    std::cout << fmt::format("{}: {} records match\n", log, got.size());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc >= 2 && std::string(argv[1]) == "decode") { // `fovea decode` semantics, passthrough args
        std::vector<std::string> args(argv + 2, argv + argc);
        return decode_main(args, std::cin, std::cout, std::cerr);
    }
    CLI::App app{"fovea-sim: device emulators, log replay and the regression harness"};
    app.require_subcommand(1);
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);

    IscanEmuOptions io;
    std::string words = "por_h,por_v,pupil_d,por_h2,por_v2,pupil_d2", start = "0x80", stop = "0x81", first_eye = "right";
    Capture ic;
    auto* isc = app.add_subcommand("iscan", "ISCAN serial eye tracker on a pty");
    add_serial(isc, io.serial);
    isc->add_option("--words", words, "word list, as configured in DQW");
    isc->add_option("--start-byte", start, "start byte (0x80, 0x84, none)");
    isc->add_option("--stop-byte", stop, "stop byte (0x81, 0x88, none)");
    isc->add_option("--first-eye", first_eye, "eye of the unsuffixed words");
    add_capture(isc, ic);
    SceneOpts iscene, sscene, hscene;
    add_scene(isc, iscene);

    FobEmuOptions fo;
    fo.serial.baud = 38400;
    fo.serial.rate_hz = 100;
    Capture fc;
    auto* fob = app.add_subcommand("fob", "Ascension Flock of Birds on a pty");
    add_serial(fob, fo.serial);
    fob->add_option("--birds", fo.birds, "receivers (1-14)");
    fob->add_flag("--ert", fo.ert, "extended range transmitter at address 1");
    fob->add_option("--sync-len", fo.sync_data_len, "data bytes after SYNC 'A' (1 or 2, [U])");
    add_capture(fob, fc);

    SmiEmuOptions so;
    Capture sc;
    auto* smi = app.add_subcommand("smi", "SMI iView X on UDP");
    smi->add_option("--host", so.host);
    smi->add_option("--command-port", so.command_port);
    smi->add_option("--data-port", so.data_port);
    smi->add_option("--rate", so.rate_hz);
    smi->add_option("--seconds", so.duration_s);
    smi->add_option("--noise", so.noise_px, "gaze noise, px");
    smi->add_option("--latency-ms", so.latency_ms);
    smi->add_option("--truth", so.truth_path);
    smi->add_option("--seed", so.seed);
    smi->add_option("--cal-step-ms", so.cal_step_ms);
    add_faults(smi, so.faults);
    add_capture(smi, sc);
    add_scene(smi, sscene);

    HidEmuOptions ho;
    double hid_seconds = 1;
    auto* hid = app.add_subcommand("hid", "HID eye tracker: write its input reports to stdout (no uhid here)");
    hid->add_option("--rate", ho.rate_hz);
    hid->add_option("--seconds", hid_seconds);
    hid->add_option("--noise", ho.noise_px, "gaze noise, px");
    hid->add_option("--truth", ho.truth_path);
    hid->add_option("--seed", ho.seed);
    hid->add_flag("--with-head", ho.with_head, "declare the head position as data");
    add_faults(hid, ho.faults);
    add_scene(hid, hscene);
    Capture hc;
    add_capture(hid, hc);

    ReplayOptions ro;
    auto* rep = app.add_subcommand("replay", "play a device log through a pty, TCP (Modbus TCP logs) or UDP");
    rep->add_option("log", ro.log)->required();
    rep->add_option("--link", ro.link, "symlink for the pty slave");
    rep->add_option("--speed", ro.speed, "1 = original timing, 2 = twice as fast, 0 = as fast as read");
    rep->add_option("--host", ro.host);
    rep->add_option("--command-port", ro.command_port, "udp: the command port (default the log's); tcp: the port to listen on (default a free one, printed)");
    rep->add_option("--data-port", ro.data_port);
    rep->add_option("--sync-timeout-ms", ro.sync_timeout_ms, "how long to wait for each logged host command");

    std::string rlog, rchk;
    bool rupdate = false;
    double rspeed = 1;
    auto* reg = app.add_subcommand("regress", "replay LOG through its adaptor; compare with --chk");
    reg->add_option("log", rlog)->required();
    reg->add_option("--chk", rchk);
    reg->add_flag("--update", rupdate, "write the output to --chk");
    reg->add_option("--speed", rspeed);

    SeatCli seat(app);

    CLI11_PARSE(app, argc, argv);
    try {
        if (reg->parsed()) return regress(rlog, rchk, rupdate, rspeed);
        if (seat.parsed()) return seat.run(g_stop);
        JsonSink sink;
        sink.record_lines = false;
        std::atomic<bool> astop{false};
        if (isc->parsed()) {
            std::string err;
            if (!iscan::parse_word_list(words, io.words, &err)) throw std::runtime_error("--words: " + err);
            auto byte = [](const std::string& s) { return s == "none" ? -1 : int(std::stoi(s, nullptr, 0)); };
            io.start_byte = byte(start), io.stop_byte = byte(stop);
            io.first_eye_left = first_eye == "left";
            apply_scene(iscene, io.observer);
            IscanEmulator e(io);
            e.start();
            std::cout << e.path() << std::endl;
            auto th = adaptor_thread(ic, e.path(), 0, 0, astop, sink);
            e.run(g_stop);
            astop = true;
            if (th.joinable()) th.join();
            std::cerr << fmt::format("fovea-sim iscan: {} records sent, adaptor got {}\n", e.records_sent(), sink.gazes());
        } else if (fob->parsed()) {
            FobEmulator e(fo);
            e.start();
            std::cout << e.path() << std::endl;
            auto th = adaptor_thread(fc, e.path(), 0, 0, astop, sink);
            e.run(g_stop);
            astop = true;
            if (th.joinable()) th.join();
            std::cerr << fmt::format("fovea-sim fob: {} records sent, adaptor got {}\n", e.records_sent(), sink.poses());
        } else if (smi->parsed()) {
            apply_scene(sscene, so.observer);
            SmiEmulator e(so);
            e.start();
            std::cout << "udp " << so.host << ":" << e.command_port() << " -> data port " << so.data_port << std::endl;
            auto th = adaptor_thread(sc, "", e.command_port(), so.data_port, astop, sink);
            e.run(g_stop);
            astop = true;
            if (th.joinable()) th.join();
            std::cerr << fmt::format("fovea-sim smi: {} samples sent, adaptor got {}\n", e.samples_sent(), sink.gazes());
        } else if (hid->parsed()) {
            // Where /dev/uhid exists these reports would go to UHID_INPUT2; here
            // they go to stdout, a capture `fovea decode hid` reads.
            apply_scene(hscene, ho.observer);
            HidEmulator e(ho);
            if (!hc.config.empty()) { // run the HID adaptor against it (fixture capture)
                toml::table t;
                make_adaptor(hc.config, {}, &t);
                if (!hc.log.empty()) t.insert_or_assign("log", hc.log);
                auto a = hid_adaptor(t, [&e] { return e.open(); });
                std::thread th([&] { run_with_retry(*a, sink, astop); });
                sleep_for_ns(int64_t(hid_seconds * 1e9));
                astop = true;
                th.join();
                std::cerr << fmt::format("fovea-sim hid: adaptor got {}\n", sink.gazes());
                return 0;
            }
            auto dev = e.open();
            uint8_t ctl[2] = {0x14, 3};
            dev->set_feature(ctl);
            std::vector<uint8_t> buf(256);
            int64_t end = mono_ns() + int64_t(hid_seconds * 1e9);
            while (!g_stop && mono_ns() < end) {
                size_t n = dev->read_input(buf, 50, nullptr);
                if (n) std::fwrite(buf.data(), 1, n, stdout);
            }
            std::fflush(stdout);
        } else if (rep->parsed()) {
            Replayer r(ro);
            r.start();
            const std::string& tr = r.header().transport;
            std::cout << (tr == "serial" ? r.path()
                          : tr == "tcp"  ? fmt::format("tcp 127.0.0.1:{}", r.tcp_port())
                                         : fmt::format("udp {}", r.command_port()))
                      << std::endl;
            r.run(g_stop);
        }
    } catch (const std::exception& e) {
        std::cerr << "fovea-sim: " << e.what() << "\n";
        return 1;
    }
    return 0;
}

// fovea bench seat: the motion seat through a real fovead (a synthetic seat
// unless --config names another, e.g. an emulated one): client command ->
// setpoint taken by the driver, envelope tracking error, and the time from
// kill -9 of the controlling client (and from a controller's silence) to the
// seat moving toward neutral, from the seat's own state records. Prints JSON
// (p50/p99); not a test. --washout-csv FILE: the washout filter's response to
// the reference manoeuvre instead (scripts/plot_washout.py).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "fovea/fovea.h"
#include "foundation/clock.h"
#include "stats.h"
#include "subprocess.h"
#include "washout_response.h"

namespace {

using fovea::mono_ns;

const char* kSyntheticSeat = R"([udp]
enabled = false

[[device]]
name = "seat"
driver = "synthetic_actuator"
kind = "seat"
rate_hz = 250

[device.seat]
pitch_max_deg = 20
roll_max_deg = 20
pitch_rate_dps = 60
roll_rate_dps = 60
pitch_accel_dps2 = 300
roll_accel_dps2 = 300
)";

struct Seat {
    fovea_client* c = nullptr;
    fovea_reader* r = nullptr;
    std::vector<fovea_seat_state> buf = std::vector<fovea_seat_state>(256);
    // New records since the last call (a view into buf).
    std::span<const fovea_seat_state> fresh() {
        size_t n = 0;
        uint64_t lost = 0;
        if (fovea_read_new(r, buf.data(), buf.size() * sizeof buf[0], &n, &lost) != FOVEA_OK) n = 0;
        return std::span<const fovea_seat_state>(buf.data(), n);
    }
    fovea_seat_state latest() {
        fovea_seat_state s{};
        fovea_latest(r, &s, sizeof s);
        return s;
    }
};

void sleep_ms(double ms) { std::this_thread::sleep_for(std::chrono::microseconds(int64_t(ms * 1000))); }

// Holds the lease with moves toward (p, r) until t_s passes.
void hold_at(fovea_commander* cmd, const char* name, double p, double r, double t_s) {
    fovea_command_reply rep;
    const int64_t end = mono_ns() + int64_t(t_s * 1e9);
    while (mono_ns() < end) {
        fovea_seat_move(cmd, name, p, r, &rep);
        sleep_ms(10);
    }
}

nlohmann::json deg_summary(std::vector<double> v) {
    auto r = [](double x) { return std::round(x * 10000) / 10000; };
    return {{"n", v.size()}, {"p50_deg", r(fovea::bench::percentile(v, 50))},
            {"p99_deg", r(fovea::bench::percentile(v, 99))}};
}

nlohmann::json ms_summary(std::vector<double> v) {
    auto r = [](double x) { return std::round(x * 100) / 100; };
    return {{"n", v.size()}, {"p50_ms", r(fovea::bench::percentile(v, 50))},
            {"p99_ms", r(fovea::bench::percentile(v, 99))}};
}

// Client command -> the record of the device tick that took its setpoint.
nlohmann::json command_latency(Seat& s, fovea_commander* cmd, const char* name, int n) {
    std::vector<double> us;
    for (int k = 0; k < n; ++k) {
        fovea_command_reply rep;
        s.fresh();
        const int64_t t0 = mono_ns();
        if (fovea_seat_move(cmd, name, 5 * std::sin(k * 0.05), 0, &rep) != FOVEA_OK) continue;
        const int64_t until = t0 + 200'000'000;
        bool got = false;
        while (!got && mono_ns() < until) {
            fovea_wait(s.r, 50);
            for (const auto& st : s.fresh())
                if (!got && st.command_seq >= rep.command_seq) {
                    us.push_back(double(st.h.t_host_ns - t0) * 1e-3);
                    got = true;
                }
        }
        sleep_ms(10);
    }
    return fovea::bench::summary_us(us);
}

// A moving target inside the envelope at 100 Hz: the shaper's lag behind it
// and the device's error against the setpoint.
nlohmann::json tracking(Seat& s, fovea_commander* cmd, const char* name, double seconds) {
    std::vector<double> dev_err, shape_err;
    const int64_t t0 = mono_ns();
    s.fresh();
    auto target = [&](int64_t t) {
        const double x = double(t - t0) * 1e-9;
        return std::pair{10 * std::sin(2 * M_PI * 0.5 * x), 8 * std::sin(2 * M_PI * 0.3 * x)};
    };
    while (mono_ns() - t0 < int64_t(seconds * 1e9)) {
        auto [p, r] = target(mono_ns());
        fovea_command_reply rep;
        fovea_seat_move(cmd, name, p, r, &rep);
        sleep_ms(10);
        for (const auto& st : s.fresh()) {
            if (std::isfinite(st.pitch_deg))
                dev_err.push_back(std::hypot(st.pitch_deg - st.cmd_pitch_deg, st.roll_deg - st.cmd_roll_deg));
            auto [tp, tr] = target(st.h.t_host_ns);
            if (st.h.t_host_ns - t0 > 1'000'000'000) // past the start-up transient
                shape_err.push_back(std::hypot(tp - st.cmd_pitch_deg, tr - st.cmd_roll_deg));
        }
    }
    return {{"device_vs_setpoint", deg_summary(dev_err)}, {"setpoint_vs_target", deg_summary(shape_err)}};
}

// Until the seat rests at neutral (or t_s passes).
void settle(Seat& s, double t_s) {
    const int64_t end = mono_ns() + int64_t(t_s * 1e9);
    while (mono_ns() < end) {
        auto st = s.latest();
        // measured within an emulated valve's deadband (0.1 deg) of neutral
        if (std::fabs(st.cmd_pitch_deg) < 1e-3 && !(std::fabs(st.pitch_deg) > 0.25) && !(st.flags & FOVEA_SEAT_CONTROLLED))
            return;
        sleep_ms(20);
    }
}

// After t_event: ms to the first record whose setpoint heads toward neutral
// (from +pitch), and to the first whose measured attitude has moved 0.01 deg
// that way (the emulator's / plant's truth).
std::pair<double, double> toward_neutral_ms(Seat& s, int64_t t_event, double from_pitch) {
    const int64_t until = t_event + 2'000'000'000;
    double setpoint = NAN;
    while (mono_ns() < until) {
        fovea_wait(s.r, 50);
        for (const auto& st : s.fresh()) {
            if (st.h.t_host_ns < t_event) continue;
            const double ms = double(st.h.t_host_ns - t_event) * 1e-6;
            if (std::isnan(setpoint) && st.cmd_pitch_rate_dps < -1e-3) setpoint = ms;
            if (!std::isfinite(st.pitch_deg)) return {setpoint, setpoint}; // no feedback: the setpoint is all we know
            if (st.pitch_deg < from_pitch - 0.01) return {setpoint, ms};
        }
    }
    return {setpoint, NAN};
}

// Until the seat rests at +p (setpoint and measured).
bool rest_at(Seat& s, double p, double t_s) {
    const int64_t end = mono_ns() + int64_t(t_s * 1e9);
    while (mono_ns() < end) {
        auto st = s.latest();
        if (std::fabs(st.cmd_pitch_deg - p) < 1e-3 && std::fabs(st.cmd_pitch_rate_dps) < 1e-3 &&
            std::fabs(st.pitch_deg - p) < 1e-3)
            return true;
        sleep_ms(5);
    }
    return false;
}

nlohmann::json turn_summary(std::vector<double>& sp, std::vector<double>& meas) {
    return {{"setpoint_turns", ms_summary(sp)}, {"measured_moves", ms_summary(meas)}};
}

// kill -9 of a client that holds the lease (a child process streaming moves).
nlohmann::json kill9(Seat& s, const std::string& run, const char* name, int reps) {
    std::vector<double> sp, meas;
    for (int k = 0; k < reps; ++k) {
        settle(s, 3);
        pid_t child = fork();
        if (child == 0) {
            fovea_commander* cmd = nullptr;
            if (fovea_command_open(&cmd, run.c_str()) != FOVEA_OK) _exit(1);
            hold_at(cmd, name, 12, 0, 30);
            _exit(0);
        }
        rest_at(s, 12, 3);
        const double at = s.latest().pitch_deg;
        s.fresh();
        const int64_t t_kill = mono_ns();
        kill(child, SIGKILL);
        waitpid(child, nullptr, 0);
        auto [a, b] = toward_neutral_ms(s, t_kill, at);
        if (std::isfinite(a)) sp.push_back(a);
        if (std::isfinite(b)) meas.push_back(b);
    }
    return turn_summary(sp, meas);
}

// A controller that stops sending but stays connected: the watchdog's time.
nlohmann::json silence(Seat& s, fovea_commander* cmd, const char* name, int reps) {
    std::vector<double> sp, meas;
    for (int k = 0; k < reps; ++k) {
        settle(s, 3);
        hold_at(cmd, name, 12, 0, 0.8); // at rest at 12 deg by the end (0.2 s at 60 deg/s)
        fovea_command_reply rep;
        fovea_seat_acquire(cmd, name, &rep); // the last word; then silence
        s.fresh();
        const int64_t t_last = mono_ns();
        auto [a, b] = toward_neutral_ms(s, t_last, s.latest().pitch_deg);
        if (std::isfinite(a)) sp.push_back(a);
        if (std::isfinite(b)) meas.push_back(b);
    }
    return turn_summary(sp, meas);
}

// An emulated seat (fovea-sim seat): the driver table that reaches it, and
// its ground truth (CLOCK_MONOTONIC per model tick, what the device was told
// and where the pneumatic model stands).
struct Emulator {
    pid_t pid = -1;
    std::string truth, table;
};

Emulator start_emulator(const std::string& transport, const std::string& dir) {
    Emulator e;
    e.truth = dir + "/truth.jsonl";
    std::vector<std::string> argv{fovea::bench::self_dir() + "/fovea-sim", "seat", "--transport", transport,
                                  "--rate", "1000", "--truth", e.truth};
    if (transport == "serial" || transport == "modbus-rtu") argv.insert(argv.end(), {"--link", dir + "/seat.tty"});
    if (transport == "serial") argv.insert(argv.end(), {"--feedback", "<255>R<Axis1a><Axis2a><Status><Fault>"});
    if (transport == "canopen") argv.insert(argv.end(), {"--bus", "unix:" + dir + "/can.sock"});
    int fd = -1;
    e.pid = fovea::bench::spawn_capture(argv, &fd);
    std::string line;
    char c;
    while (read(fd, &c, 1) == 1 && c != '\n') line.push_back(c); // the first line says where the seat is
    // fd stays open: the emulator may write more.
    if (transport == "serial")
        e.table = "driver = \"seat_serial\"\npath = \"" + line + "\"\nrate_hz = 100\n"
                  "feedback = \"<255>R<Axis1a><Axis2a><Status><Fault>\"\n";
    else if (transport == "modbus-rtu")
        e.table = "driver = \"seat_modbus\"\ntransport = \"rtu\"\npath = \"" + line + "\"\nrate_hz = 100\n";
    else if (transport == "modbus-tcp")
        e.table = "driver = \"seat_modbus\"\ntransport = \"tcp\"\nport = " + line.substr(line.rfind(':') + 1) +
                  "\nrate_hz = 100\n";
    else
        e.table = "driver = \"seat_canopen\"\nbus = \"" + line.substr(line.find(' ') + 1) + "\"\nrate_hz = 100\n";
    return e;
}

struct TruthTick {
    int64_t t_ns;
    double target_pitch, pitch;
};

std::vector<TruthTick> read_truth(const std::string& path) {
    std::vector<TruthTick> out;
    std::ifstream in(path);
    for (std::string l; std::getline(in, l);) {
        auto j = nlohmann::json::parse(l, nullptr, false);
        if (j.is_discarded() || !j.contains("t_ns")) continue;
        out.push_back({j["t_ns"].get<int64_t>(), j.value("target_pitch_deg", 0.0), j.value("pitch_deg", 0.0)});
    }
    return out;
}

// Client command -> the device holding the new target (bytes on the wire,
// decoded by the emulator), from rest, per step.
nlohmann::json command_to_wire(Seat& s, fovea_commander* cmd, const char* name, const std::string& truth, int n) {
    std::vector<int64_t> sent;
    for (int k = 0; k < n; ++k) {
        settle(s, 3);
        fovea_command_reply rep;
        sent.push_back(mono_ns());
        fovea_seat_move(cmd, name, 2, 0, &rep);
        hold_at(cmd, name, 2, 0, 0.25);
        fovea_seat_release(cmd, name, &rep);
    }
    settle(s, 3);
    std::vector<double> us;
    auto tr = read_truth(truth);
    for (int64_t t0 : sent)
        for (const auto& t : tr)
            if (t.t_ns > t0 && t.target_pitch > 1e-3) {
                us.push_back(double(t.t_ns - t0) * 1e-3);
                break;
            }
    return fovea::bench::summary_us(us);
}

// kill -9 of the controller -> the emulated seat's own attitude heads to
// neutral (from its truth).
nlohmann::json kill9_truth(Seat& s, const std::string& run, const char* name, const std::string& truth, int reps) {
    std::vector<std::pair<int64_t, double>> kills;
    for (int k = 0; k < reps; ++k) {
        settle(s, 5);
        pid_t child = fork();
        if (child == 0) {
            fovea_commander* cmd = nullptr;
            if (fovea_command_open(&cmd, run.c_str()) != FOVEA_OK) _exit(1);
            hold_at(cmd, name, 8, 0, 30);
            _exit(0);
        }
        const int64_t until = mono_ns() + 4'000'000'000;
        while (mono_ns() < until && !(std::fabs(s.latest().pitch_deg - 8) < 0.2)) sleep_ms(5);
        sleep_ms(300); // at rest, within the model's deadband
        kills.push_back({mono_ns(), 0});
        kill(child, SIGKILL);
        waitpid(child, nullptr, 0);
    }
    settle(s, 5);
    auto tr = read_truth(truth);
    std::vector<double> ms_target, ms_moving;
    for (auto [t0, _] : kills) {
        double at = NAN, first_target = NAN;
        for (const auto& t : tr) {
            if (t.t_ns <= t0) {
                at = t.pitch;
                continue;
            }
            if (std::isnan(first_target) && t.target_pitch < 8 - 0.01) first_target = double(t.t_ns - t0) * 1e-6;
            if (t.pitch < at - 0.01) {
                ms_moving.push_back(double(t.t_ns - t0) * 1e-6);
                break;
            }
        }
        if (std::isfinite(first_target)) ms_target.push_back(first_target);
    }
    return {{"device_target_turns", ms_summary(ms_target)}, {"seat_moves", ms_summary(ms_moving)}};
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"fovea bench seat: command latency, envelope tracking, watchdog"};
    std::string csv, config, seat = "seat", transport;
    int n = 500, reps = 10;
    double seconds = 5;
    bool json_out = false;
    app.add_option("--washout-csv", csv, "write the washout response to the reference manoeuvre and exit");
    app.add_option("--config", config, "a fovead config with the seat to bench (default: a synthetic seat)");
    app.add_option("--seat", seat, "the seat's device name (seat)");
    app.add_option("--transport", transport, "an emulated seat (fovea-sim seat): serial | modbus-rtu | modbus-tcp | canopen");
    app.add_option("--commands", n, "commands for the latency figure (500)");
    app.add_option("--reps", reps, "kill -9 / silence repetitions (10)");
    app.add_option("--seconds", seconds, "tracking run (5 s)");
    app.add_flag("--json", json_out, "JSON only");
    CLI11_PARSE(app, argc, argv);
    if (!csv.empty()) {
        std::string err = fovea::bench::washout_csv(csv);
        if (!err.empty()) std::fprintf(stderr, "fovea bench seat: %s\n", err.c_str());
        return err.empty() ? 0 : 1;
    }

    char tmpl[] = "/tmp/fovea-bench-seat-XXXXXX";
    std::string dir = mkdtemp(tmpl);
    std::string cfg = dir + "/fovead.toml", run = dir + "/run";
    Emulator emu;
    if (!transport.empty()) {
        emu = start_emulator(transport, dir);
        std::string c = kSyntheticSeat;
        const std::string synth = "driver = \"synthetic_actuator\"\nkind = \"seat\"\nrate_hz = 250\n";
        c.replace(c.find(synth), synth.size(), emu.table);
        std::ofstream(cfg) << c;
    } else if (config.empty()) {
        std::ofstream(cfg) << kSyntheticSeat;
    } else {
        cfg = config;
    }
    pid_t d = fovea::bench::spawn({fovea::bench::self_dir() + "/fovead", "--quiet", "--config", cfg, "--runtime-dir", run});
    Seat s;
    fovea_commander* cmd = nullptr;
    uint32_t id = 0;
    for (int i = 0; i < 500; ++i) {
        sleep_ms(20);
        if (!s.c && fovea_open(&s.c, run.c_str()) != FOVEA_OK) continue;
        if (fovea_stream_find(s.c, "seat.state", &id) != FOVEA_OK) continue;
        if (!s.r && fovea_reader_open(s.c, id, &s.r) != FOVEA_OK) continue;
        if (s.latest().h.seq > 0 && fovea_command_open(&cmd, run.c_str()) == FOVEA_OK) break;
    }
    if (!cmd) {
        std::fprintf(stderr, "fovea bench seat: fovead or its seat did not come up in %s\n", run.c_str());
        kill(d, SIGTERM);
        return 1;
    }
    sleep_ms(600); // the shaper starts from the first measured attitude
    nlohmann::json out;
    out["bench"] = "seat";
    out["device"] = !transport.empty() ? "fovea-sim seat --transport " + transport + " (driver at 100 Hz)"
                    : config.empty()    ? "synthetic seat, 250 Hz"
                                        : config;
    if (!transport.empty()) { // the emulator's truth: what reached the device, and when
        out["command_to_wire"] = command_to_wire(s, cmd, seat.c_str(), emu.truth, std::min(n, 40));
        out["kill9_to_neutral_truth"] = kill9_truth(s, run, seat.c_str(), emu.truth, reps);
        fovea_command_close(cmd);
        kill(d, SIGTERM);
        waitpid(d, nullptr, 0);
        kill(emu.pid, SIGTERM);
        waitpid(emu.pid, nullptr, 0);
        std::printf("%s\n", out.dump(json_out ? -1 : 2).c_str());
        return 0;
    }
    out["command_to_setpoint"] = command_latency(s, cmd, seat.c_str(), n);
    out["tracking"] = tracking(s, cmd, seat.c_str(), seconds);
    fovea_command_reply rep;
    fovea_seat_release(cmd, seat.c_str(), &rep);
    out["kill9_to_neutral"] = kill9(s, run, seat.c_str(), reps);
    out["silence_to_neutral"] = silence(s, cmd, seat.c_str(), reps);
    out["watchdog_ms"] = 100;
    fovea_command_close(cmd);
    kill(d, SIGTERM);
    waitpid(d, nullptr, 0);
    std::printf("%s\n", out.dump(json_out ? -1 : 2).c_str());
    return 0;
}

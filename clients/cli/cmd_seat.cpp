// fovea seat status|acquire|move|burst|neutral|stop|watch: the motion seat
// from the shell (docs/seat.md, "CLI"). The lease belongs to this process's
// command connection: a command that moves the seat holds it (keepalive
// every 30 ms, well inside the default 100 ms watchdog) for --hold S seconds
// or until Ctrl-C, then releases; the seat then returns to neutral.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include <fmt/format.h>

#include "fovea/fovea.hpp"
#include "options.h"
#include "record_format.h"

namespace fovea::cli {

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* kUsage =
    "usage: fovea seat status [--seat NAME] [--json]\n"
    "       fovea seat acquire [--seat NAME] [--hold S]\n"
    "       fovea seat move PITCH ROLL [--seat NAME] [--hold S]\n"
    "       fovea seat burst PITCH ROLL [--accel DEG_S2] [--duration S] [--seat NAME] [--hold S]\n"
    "       fovea seat neutral [--seat NAME] [--hold S]\n"
    "       fovea seat stop [--seat NAME]\n"
    "       fovea seat watch [--seat NAME] [--json] [--count N] [--seconds S]\n"
    "angles in degrees: pitch positive nose up, roll positive right side down\n";

struct SeatRef {
    std::string name, stream;
    nlohmann::json device;
};

// The seat asked for, else the primary one (from the daemon's device list).
SeatRef find_seat(Client& c, const Options& o) {
    auto devs = nlohmann::json::parse(c.control(R"({"cmd":"devices"})"))["devices"];
    const auto want = o.value("--seat");
    const nlohmann::json* pick = nullptr;
    for (const auto& d : devs) {
        if (!d.contains("seat")) continue;
        if (want ? d["name"] == *want : (!pick || (d.value("primary", false) && !pick->value("primary", false))))
            pick = &d;
    }
    if (!pick) throw std::runtime_error(want ? fmt::format("no seat named \"{}\"", *want) : "no seat is configured");
    SeatRef s{(*pick)["name"], "", *pick};
    for (const auto& st : (*pick)["streams"])
        if (st.get<std::string>().rfind("seat.state", 0) == 0) s.stream = st;
    return s;
}

int print_reply(const char* what, const fovea_command_reply& r) {
    if (r.status == FOVEA_CMD_REFUSED) {
        std::fprintf(stderr, "fovea seat %s: refused: %s\n", what, r.reason);
        return 1;
    }
    std::string applied;
    for (uint32_t i = 0; i < r.axis_count; ++i) applied += fmt::format("{}{:g}", i ? " " : "", r.applied[i]);
    std::printf("%s: %s%s%s%s (command %llu)\n", what, r.status == FOVEA_CMD_CLAMPED ? "clamped" : "accepted",
                applied.empty() ? "" : " [", applied.c_str(), applied.empty() ? "" : "]", (unsigned long long)r.command_seq);
    if (r.reason[0]) std::printf("  %s\n", r.reason);
    std::fflush(stdout);
    return 0;
}

// Keeps the lease: acquire (a keepalive that moves nothing) every 30 ms.
int hold(Commander& cmd, const std::string& seat, double seconds) {
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds > 0 ? seconds : 1e9);
    while (!g_stop && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(30));
        fovea_command_reply r = cmd.acquire(seat);
        if (r.status == FOVEA_CMD_REFUSED) {
            std::fprintf(stderr, "fovea seat: lost the lease: %s\n", r.reason);
            return 1;
        }
    }
    cmd.release(seat);
    return 0;
}

int status(Client& c, const SeatRef& s, bool json) {
    nlohmann::json out = s.device["seat"];
    out["name"] = s.name;
    out["state"] = s.device["state"];
    out["stream"] = s.stream;
    if (!s.stream.empty()) {
        auto r = c.reader<fovea_seat_state>(s.stream);
        for (int i = 0; i < 20; ++i) { // the newest record, if the seat publishes
            if (auto st = r.latest()) {
                out["latest"] = record_json(0, &*st);
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }
    if (json) {
        std::printf("%s\n", out.dump(2).c_str());
        return 0;
    }
    std::printf("seat %s (%s), stream %s\n", s.name.c_str(), out["state"].get<std::string>().c_str(), s.stream.c_str());
    std::printf("  controller: %s\n", out["controlled"].get<bool>() ? out["controller"].get<std::string>().c_str() : "(none)");
    for (const char* ax : {"pitch", "roll"}) {
        const auto& e = out["envelope"][ax];
        std::printf("  %-5s [%g, %g] deg, %g deg/s, %g deg/s^2, neutral %g\n", ax, e["min_deg"].get<double>(),
                    e["max_deg"].get<double>(), e["max_rate_dps"].get<double>(), e["max_accel_dps2"].get<double>(),
                    e["neutral_deg"].get<double>());
    }
    std::printf("  watchdog %g ms (tripped %llu times), out of envelope: %s\n", out["watchdog_ms"].get<double>(),
                (unsigned long long)out["watchdog_trips"].get<uint64_t>(), out["out_of_envelope"].get<std::string>().c_str());
    if (out.contains("latest")) {
        const auto& l = out["latest"];
        std::printf("  now: pitch %.2f roll %.2f deg, commanded %.2f %.2f, flags %s\n",
                    l["pitch_deg"].is_null() ? NAN : l["pitch_deg"].get<double>(),
                    l["roll_deg"].is_null() ? NAN : l["roll_deg"].get<double>(), l["cmd_pitch_deg"].get<double>(),
                    l["cmd_roll_deg"].get<double>(), l["flag_names"].get<std::string>().c_str());
    }
    return 0;
}

} // namespace

int cmd_seat(const Args& a) {
    Options o(a);
    const auto verb = o.positional();
    if (!verb) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    try {
        Client c(o.runtime_dir());
        const SeatRef s = find_seat(c, o);
        if (*verb == "status") return status(c, s, o.flag("--json"));
        if (*verb == "watch") {
            Args t{s.stream};
            for (const char* k : {"--count", "--seconds", "--runtime-dir"})
                if (auto v = o.value(k)) t.insert(t.end(), {k, *v});
            if (o.flag("--json")) t.push_back("--json");
            return cmd_tail(t);
        }
        Commander cmd(o.runtime_dir());
        const double hold_s = o.number("--hold", 0);
        auto attitude = [&](double& p, double& r) {
            auto ps = o.positional(1), rs = o.positional(2);
            if (!ps || !rs) throw std::invalid_argument(fmt::format("{} needs PITCH ROLL (degrees)", *verb));
            size_t n1 = 0, n2 = 0;
            p = std::stod(*ps, &n1);
            r = std::stod(*rs, &n2);
            if (n1 != ps->size() || n2 != rs->size()) throw std::invalid_argument("PITCH and ROLL must be numbers");
        };
        fovea_command_reply r{};
        if (*verb == "stop") return print_reply("stop", cmd.stop(s.name));
        if (*verb == "acquire") r = cmd.acquire(s.name);
        else if (*verb == "neutral") r = cmd.neutral(s.name);
        else if (*verb == "move") {
            double p, ro;
            attitude(p, ro);
            r = cmd.move(s.name, p, ro);
        } else if (*verb == "burst") {
            double p, ro;
            attitude(p, ro);
            r = cmd.burst(s.name, p, ro, o.number("--accel", 0), o.number("--duration", 0));
        } else {
            std::fputs(kUsage, stderr);
            return 2;
        }
        if (print_reply(verb->c_str(), r)) return 1;
        return hold(cmd, s.name, hold_s);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "fovea seat: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea seat: %s\n", e.what());
        return 1;
    }
}

} // namespace fovea::cli

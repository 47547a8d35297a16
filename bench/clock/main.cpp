// fovea bench clock: clock sync over loopback UDP against its own fovead. The
// client's clock is CLOCK_MONOTONIC scaled by (1 + drift) and offset, so each
// run's true error is known: reports the error of the mapped daemon time and
// the bound the client claimed (µs, p50/p99), how often the error exceeded
// the bound (it should never), and the drift estimate. Prints JSON; not a test.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "fovea/fovea.h"
#include "foundation/clock.h"
#include "stats.h"
#include "subprocess.h"

namespace {

struct Skewed {
    int64_t offset_ns;
    int64_t ppb; // parts per 1e9
    int64_t at(int64_t mono) const { return offset_ns + mono + int64_t(__int128(mono) * ppb / 1'000'000'000); }
    static int64_t read(void* self) { return static_cast<Skewed*>(self)->at(fovea::mono_ns()); }
};

// The daemon's UDP port from its control socket (status), or -1.
int udp_port(const std::string& run) {
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s/control", run.c_str());
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        close(fd);
        return -1;
    }
    const std::string req = "{\"cmd\":\"status\"}\n";
    (void)!send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    std::string line;
    char c;
    while (recv(fd, &c, 1, 0) == 1 && c != '\n') line.push_back(c);
    close(fd);
    auto j = nlohmann::json::parse(line, nullptr, false);
    return j.is_object() && j.contains("udp") ? j["udp"].value("port", -1) : -1;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"fovea bench clock: clock-sync error against its bound over loopback"};
    int runs = 100, gap_ms = 50, probes = 8;
    double drift_ppm = 50, offset_s = 2.5;
    bool json_out = false;
    app.add_option("--runs", runs, "sync runs (100)");
    app.add_option("--gap-ms", gap_ms, "time between runs (50)");
    app.add_option("--probes", probes, "exchanges per run (8)");
    app.add_option("--drift-ppm", drift_ppm, "client clock rate error (50)");
    app.add_option("--offset-s", offset_s, "client clock offset (2.5)");
    app.add_flag("--json", json_out, "JSON only");
    CLI11_PARSE(app, argc, argv);

    char tmpl[] = "/tmp/fovea-bench-clock-XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    const std::string cfg = dir + "/fovead.toml", run = dir + "/run";
    std::ofstream(cfg) << "[udp]\nport = 0\n\n[[device]]\nname = \"synthetic\"\ndriver = \"synthetic\"\nrate_hz = 250\n";
    pid_t d = fovea::bench::spawn({fovea::bench::self_dir() + "/fovead", "--quiet", "--config", cfg, "--runtime-dir", run});
    int port = -1;
    for (int i = 0; i < 500 && port < 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        port = udp_port(run);
    }
    if (port < 0) {
        std::fprintf(stderr, "fovea bench clock: fovead did not come up in %s\n", run.c_str());
        kill(d, SIGTERM);
        return 1;
    }
    Skewed clk{int64_t(offset_s * 1e9), int64_t(std::llround(drift_ppm * 1000))};
    fovea_clock_config c{};
    c.size = sizeof c;
    c.port = uint16_t(port);
    c.probes = uint32_t(probes);
    c.clock = &Skewed::read;
    c.clock_ctx = &clk;
    fovea_clock_sync* s = nullptr;
    if (fovea_clock_sync_open(&s, &c) != FOVEA_OK) {
        std::fprintf(stderr, "fovea bench clock: %s\n", fovea_last_error());
        kill(d, SIGTERM);
        return 1;
    }
    std::vector<double> err_us, bound_us, rtt_us, run_ms;
    int over = 0, failed = 0;
    fovea_clock_estimate e{};
    e.size = sizeof e;
    for (int k = 0; k < runs; ++k) {
        if (k) std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
        const int64_t t0 = fovea::mono_ns();
        if (fovea_clock_sync_run(s, &e) != FOVEA_OK) {
            ++failed;
            continue;
        }
        run_ms.push_back(double(fovea::mono_ns() - t0) * 1e-6);
        const int64_t t = e.ref_daemon_ns;
        const double err = double(fovea_clock_to_local(&e, t) - clk.at(t));
        const double bound = double(fovea_clock_bound(&e, t));
        over += std::fabs(err) > bound;
        err_us.push_back(std::fabs(err) * 1e-3);
        bound_us.push_back(bound * 1e-3);
        rtt_us.push_back(double(e.rtt_ns) * 1e-3);
    }
    fovea_clock_sync_close(s);
    kill(d, SIGTERM);
    waitpid(d, nullptr, 0);
    std::filesystem::remove_all(dir);
    nlohmann::json out{{"bench", "clock"},
                       {"runs", runs},
                       {"runs_failed", failed},
                       {"probes_per_run", probes},
                       {"client_drift_ppm", drift_ppm},
                       {"client_offset_s", offset_s},
                       {"abs_error", fovea::bench::summary_us(err_us)},
                       {"bound", fovea::bench::summary_us(bound_us)},
                       {"best_rtt", fovea::bench::summary_us(rtt_us)},
                       {"run_ms_p50", std::round(fovea::bench::percentile(run_ms, 50) * 100) / 100},
                       {"error_above_bound", over},
                       {"drift_estimate_ppm", e.drift_ppm},
                       {"drift_bound_ppm", e.drift_bound_ppm},
                       {"drift_true_ppm", -drift_ppm}};
    std::printf("%s\n", out.dump(json_out ? -1 : 2).c_str());
    return 0;
}

// The latency bench: starts fovead with a synthetic tracker at the given
// rate in a private runtime folder, runs reader processes phase by phase, and
// prints one JSON object with shm_wait, shm_spin, shm_paced, udp, the machine's floor for them, lsl (pylsl to pylsl), lsl_native and
// lsl_bridge (Fovea's gaze through `fovea lsl` / a Python bridge to a pylsl inlet) and the writer-cost
// sweep over reader counts.
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "floor.h"
#include "fovea/fovea.hpp"
#include "keep_awake.h"
#include "latency.h"
#include "stats.h"
#include "subprocess.h"

namespace fovea::bench {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct DaemonProc {
    pid_t pid = -1;
    std::string runtime;
    ~DaemonProc() { stop(); }
    void stop() {
        if (pid > 0) {
            kill(pid, SIGTERM);
            waitpid(pid, nullptr, 0);
            pid = -1;
        }
    }
};

// Waits until the daemon answers on its control socket.
json wait_status(const std::string& runtime, int timeout_ms) {
    auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < until) {
        try {
            Client c(runtime);
            return json::parse(c.control("{\"cmd\":\"status\"}"));
        } catch (const std::exception&) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
    throw std::runtime_error("fovead did not come up within " + std::to_string(timeout_ms) + " ms");
}

using Hist = std::map<int64_t, uint64_t>;

Hist add_buckets(Hist h, const json& sparse) {
    for (const auto& b : sparse) h[b[0].get<int64_t>()] += b[1].get<uint64_t>();
    return h;
}

Hist pipeline_hist(const std::string& runtime) {
    Hist h;
    const json st = wait_status(runtime, 2000);
    for (const auto& d : st["devices"]) h = add_buckets(std::move(h), d["pipeline_hist"]);
    return h;
}

// The UDP publisher's own split of a datagram's latency (docs/protocol.md §6).
std::pair<Hist, Hist> udp_hists(const std::string& runtime) {
    const json udp = wait_status(runtime, 2000)["udp"];
    return {add_buckets({}, udp["wake_lag_hist"]), add_buckets({}, udp["send_lag_hist"])};
}

// Percentiles of the writer's per-sample cost between two histogram snapshots.
json hist_delta(const Hist& a, const Hist& b) {
    std::vector<std::pair<int64_t, uint64_t>> d;
    uint64_t total = 0;
    for (auto& [k, v] : b) {
        auto it = a.find(k);
        uint64_t n = v - (it == a.end() ? 0 : it->second);
        if (n) d.push_back({k, n}), total += n;
    }
    auto pct = [&](double p) {
        uint64_t want = uint64_t(p / 100 * double(total)), acc = 0;
        for (auto& [k, n] : d)
            if ((acc += n) >= want && want > 0) return k;
        return d.empty() ? int64_t(0) : d.back().first;
    };
    return {{"samples", total}, {"p50_ns", pct(50)}, {"p99_ns", pct(99)}};
}

// Issue 8's latency targets against this run's figures and the machine's
// floor for each (a target under its floor cannot be met on this machine).
json judge_targets(const json& out) {
    struct Target {
        const char* phase;
        const char* stat;
        double limit_us;
        const char* floor;
    };
    static const Target targets[] = {{"shm_spin", "p50_us", 0.5, "cache_line"},
                                     {"shm_wait", "p99_us", 20, "futex_wake"},
                                     {"udp", "p99_us", 60, "udp_loopback"}};
    json j = json::object();
    for (const Target& t : targets) {
        const json& got = out[t.phase];
        const json& floor = out["floor"][t.floor];
        if (!got.contains(t.stat) || !got[t.stat].is_number()) continue;
        const double v = got[t.stat].get<double>();
        json row{{"stat", t.stat}, {"limit_us", t.limit_us}, {"value_us", v}, {"met", v <= t.limit_us}};
        if (floor.contains(t.stat) && floor[t.stat].is_number()) {
            row["floor_us"] = floor[t.stat];
            row["floor_under_limit"] = floor[t.stat].get<double>() <= t.limit_us;
        }
        j[t.phase] = row;
    }
    return j;
}

std::string python_for_lsl() {
    std::string venv = FOVEA_VENV_PYTHON;
    return access(venv.c_str(), X_OK) == 0 ? venv : "python3";
}

} // namespace

int run_latency(const LatencyOptions& o) {
    const double seconds = o.seconds;
    const double rate = o.rate_hz;
    std::vector<int> reader_counts = {1, 8, 32};
    if (o.readers > 0) reader_counts = {o.readers};

    char tmpl[] = "/tmp/fovea-bench-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    DaemonProc d;
    d.runtime = tmpl;
    std::string cfg = d.runtime + "/bench.toml";
    std::ofstream(cfg) << fmt::format(
        "[udp]\nport = 0\n\n[[device]]\nname = \"bench\"\ndriver = \"synthetic\"\nmode = \"random\"\n"
        "rate_hz = {}\nnoise_deg = 0.1\n", rate);
    std::string bindir = self_dir();
    // A spinning (or paced) reader must own its core, or the writer it waits
    // for queues behind it: for those phases the daemon goes to CPU 0 and the
    // reader to the others. Waiting readers run unpinned (a pinned, idle vCPU wakes slowly).
    const int ncpu = int(std::thread::hardware_concurrency());
    const bool pin = ncpu >= 2 && o.pin;
    Cpus all_cpus, daemon_cpus{0}, spin_cpus;
    for (int c = 0; c < ncpu; ++c) all_cpus.push_back(c);
    for (int c = 1; c < ncpu; ++c) spin_cpus.push_back(c);
    d.pid = spawn({bindir + "/fovead", "--config", cfg, "--runtime-dir", d.runtime, "--quiet"});
    json st = wait_status(d.runtime, 5000);
    int port = st["udp"]["port"].get<int>();
    std::this_thread::sleep_for(std::chrono::milliseconds(300)); // let the tracker settle

    std::string secs = fmt::format("{}", seconds);
    auto reader = [&](const std::string& mode) {
        return std::vector<std::string>{bindir + "/fovea-bench-latency", "--reader", mode, "--seconds", secs,
                                        "--runtime-dir", d.runtime, "--port", std::to_string(port)};
    };
    json out;
    for (const char* mode : {"shm_wait", "shm_spin", "shm_paced", "udp"}) {
        // A paced reader polls too (from just before each record is due).
        const bool spin = pin && (std::string(mode) == "shm_spin" || std::string(mode) == "shm_paced");
        // A spinning reader keeps its own core awake; the daemon's core needs the
        // spinner (a paced reader's core idles while its timer runs: it gets one too).
        KeepAwake awake(o.keep_awake, std::string(mode) == "shm_spin" && spin ? daemon_cpus : Cpus{});
        if (spin) set_process_affinity(d.pid, daemon_cpus);
        const auto udp_before = udp_hists(d.runtime);
        std::string text = run_capture(reader(mode), spin ? spin_cpus : Cpus{});
        if (spin) set_process_affinity(d.pid, all_cpus);
        out[mode] = json::parse(text, nullptr, false);
        if (out[mode].is_discarded()) out[mode] = {{"error", "reader produced no result"}};
        else if (std::string(mode) == "udp") { // fovead's side of it, ns bucket bounds
            const auto udp_after = udp_hists(d.runtime);
            out[mode]["publisher_wake_ns"] = hist_delta(udp_before.first, udp_after.first);
            out[mode]["sendto_done_ns"] = hist_delta(udp_before.second, udp_after.second);
        }
    }

    // The same hand-offs with no Fovea code between, while the daemon and its
    // tracker run as they did for the phases above.
    out["floor"] = machine_floor(seconds, rate, o.keep_awake);

    // LSL reference: pylsl outlet -> inlet in two processes, loopback only.
    std::string py = python_for_lsl();
    std::string script = std::string(FOVEA_SOURCE_DIR) + "/bench/lsl_latency.py";
    if (run_status({py, "-c", "import pylsl"}) == 0 && access(script.c_str(), R_OK) == 0) {
        KeepAwake awake(o.keep_awake); // the same host conditions as the shm and UDP phases
        json l = json::parse(run_capture({py, script, "--seconds", secs, "--rate", fmt::format("{}", rate)}),
                             nullptr, false); // not pinned: it runs its own outlet and inlet processes
        out["lsl"] = l.is_discarded() ? json{{"error", "lsl bench failed"}} : l;
    } else {
        out["lsl"] = {{"skipped", "pylsl not importable (run scripts/bootstrap.sh)"}};
    }

    // Fovea's own LSL outlets on this daemon's gaze stream, native (`fovea lsl`)
    // and the Python bridge it was chosen over (docs/sessions.md).
    const std::string fovea_script = std::string(FOVEA_SOURCE_DIR) + "/bench/lsl_fovea_latency.py";
    for (const char* via : {"native", "bridge"}) {
        const std::string key = std::string("lsl_") + via;
        if (!out["lsl"].contains("p50_us") || access(fovea_script.c_str(), R_OK) != 0) {
            out[key] = {{"skipped", "pylsl not importable (run scripts/bootstrap.sh)"}};
            continue;
        }
        KeepAwake awake(o.keep_awake);
        json l = json::parse(run_capture({py, fovea_script, "--via", via, "--seconds", secs, "--runtime-dir", d.runtime,
                                          "--fovea", bindir + "/fovea"}),
                             nullptr, false);
        out[key] = l.is_discarded() ? json{{"error", "lsl_fovea_latency.py failed"}} : l;
    }

    // Writer cost against the number of waiting readers.
    json sweep = json::array();
    for (int n : reader_counts) {
        auto before = pipeline_hist(d.runtime);
        std::vector<pid_t> pids;
        std::vector<int> fds;
        for (int i = 0; i < n; ++i) {
            int fd;
            pids.push_back(spawn_capture(reader("shm_wait"), &fd));
            fds.push_back(fd);
        }
        std::vector<double> p50s;
        for (size_t i = 0; i < pids.size(); ++i) {
            json r = json::parse(read_all_and_wait(pids[i], fds[i]), nullptr, false);
            if (!r.is_discarded() && r.contains("p50_us") && r["p50_us"].is_number()) p50s.push_back(r["p50_us"]);
        }
        auto after = pipeline_hist(d.runtime);
        sweep.push_back({{"readers", n},
                         {"writer_ns", hist_delta(before, after)},
                         {"reader_p50_us_median", std::round(percentile(p50s, 50) * 100) / 100}});
    }
    out["readers"] = sweep;
    d.stop();
    fs::remove_all(d.runtime);

    out["targets"] = judge_targets(out);
    if (out["shm_wait"].contains("p50_us") && out["lsl"].contains("p50_us"))
        out["lsl_over_shm_wait_p50"] =
            std::round(out["lsl"]["p50_us"].get<double>() / out["shm_wait"]["p50_us"].get<double>() * 10) / 10;
    utsname u{};
    uname(&u);
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    out["meta"] = {{"rate_hz", rate}, {"seconds_per_phase", seconds}, {"date", date},
                   {"spin_phase_pinned", pin},
                   {"keep_awake", to_string(o.keep_awake)},
                   {"machine", fmt::format("{} {} {} cpus", u.machine, u.release, std::thread::hardware_concurrency())}};
    std::printf("%s\n", out.dump(o.json ? -1 : 2).c_str());
    return 0;
}

} // namespace fovea::bench

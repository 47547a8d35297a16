// fovea bench sessions [--seconds S] [--rate HZ] [--json]: records every stream
// of a synthetic tracker at HZ (default 2000) for S seconds, with and without
// fdatasync, then replays the recording as fast as possible. One JSON object:
//   record_sync / record_nosync: samples, samples_per_s, bytes_per_s,
//     cpu_us_per_sample (the recorder's user+system time / samples),
//     flush_ms p50/p99 (one write + fdatasync of every stream's new samples), lost
//   replay_load: the codec streaming the file back into records (samples/s)
//   replay_fast: the replay daemon publishing them flat out (samples/s), and
//     its peak RSS (VmHWM: the streaming reader keeps it flat in the length)
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cpu_time.h"
#include "sessions/record/recorder.h"
#include "stats.h"
#include "subprocess.h"
#include "xdf_replay/codec.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace fovea;

namespace {

double pct(const std::vector<float>& v, double p) { // bench/common/stats.h's percentile, on floats
    std::vector<double> d(v.begin(), v.end());
    return bench::percentile(d, p);
}

// A live process's peak resident set (VmHWM), MB; -1 if unreadable.
double peak_rss_mb(pid_t pid) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(f, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::round(std::stod(line.substr(6)) / 102.4) / 10;
    return -1;
}

struct Daemon {
    pid_t pid = -1;
    ~Daemon() {
        if (pid > 0) kill(pid, SIGTERM), waitpid(pid, nullptr, 0);
    }
};

std::unique_ptr<Client> wait_client(const std::string& rt) {
    for (int i = 0; i < 200; ++i) {
        try {
            return std::make_unique<Client>(rt);
        } catch (const std::exception&) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
    throw std::runtime_error("fovead did not come up");
}

json record(const std::string& rt, const std::string& path, double seconds, bool sync) {
    Client c(rt);
    sessions::RecordOptions o;
    o.path = path;
    o.sync = sync;
    sessions::Recorder rec(c, o);
    const double c0 = bench::process_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) rec.step(10);
    rec.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = bench::process_cpu_seconds() - c0;
    const auto p = rec.progress();
    uint64_t n = 0, lost = 0;
    json per = json::object();
    for (const auto& s : p.streams) n += s.samples, lost += s.lost, per[s.name] = s.samples;
    return {{"samples", n}, {"streams", per}, {"seconds", std::round(wall * 100) / 100},
            {"samples_per_s", std::round(double(n) / wall)}, {"bytes_per_s", std::round(double(p.bytes_on_file) / wall)},
            {"cpu_us_per_sample", std::round(cpu / double(n) * 1e6 * 100) / 100},
            {"flush_ms", {{"n", rec.flush_ms().size()}, {"p50", std::round(pct(rec.flush_ms(), 50) * 100) / 100},
                          {"p99", std::round(pct(rec.flush_ms(), 99) * 100) / 100}}},
            {"lost", lost}};
}

} // namespace

int main(int argc, char** argv) {
    double seconds = 5, rate = 2000;
    bool compact = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--seconds" && i + 1 < argc) seconds = std::atof(argv[++i]);
        else if (a == "--rate" && i + 1 < argc) rate = std::atof(argv[++i]);
        else if (a == "--json") compact = true;
        else {
            std::fprintf(stderr, "usage: fovea bench sessions [--seconds S] [--rate HZ] [--json]\n");
            return 2;
        }
    }
    try {
        char tmpl[] = "/tmp/fovea-bench-sessions-XXXXXX";
        if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
        const std::string dir = tmpl, bin = bench::self_dir();
        json out;
        {
            std::ofstream(dir + "/live.toml") << fmt::format(
                "[udp]\nport = 0\n\n[[device]]\nname = \"bench\"\ndriver = \"synthetic\"\nrate_hz = {}\nnoise_deg = 0.1\n",
                rate);
            fs::create_directories(dir + "/live");
            Daemon d;
            d.pid = bench::spawn({bin + "/fovead", "--config", dir + "/live.toml", "--runtime-dir", dir + "/live", "--quiet"});
            wait_client(dir + "/live");
            out["record_sync"] = record(dir + "/live", dir + "/sync.xdf", seconds, true);
            out["record_nosync"] = record(dir + "/live", dir + "/nosync.xdf", seconds, false);
        }
        const auto t0 = std::chrono::steady_clock::now();
        uint64_t read = 0;
        {
            replay::ReplayReader r(dir + "/sync.xdf"); // the outline pass, then every record in time order
            for (replay::ReplayRecord rec; r.next(rec);) read += rec.is_gaze;
        }
        const double load = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        out["replay_load"] = {{"samples", read}, {"seconds", std::round(load * 1000) / 1000},
                              {"file_bytes", fs::file_size(dir + "/sync.xdf")},
                              {"samples_per_s", std::round(double(read) / load)}};
        {
            std::ofstream(dir + "/replay.toml") << "[udp]\nport = 0\n\n[[device]]\nname = \"replay\"\ndriver = "
                                                   "\"xdf_replay\"\npaused = true\nspeed = 0\npath = \""
                                                << dir << "/sync.xdf\"\n";
            fs::create_directories(dir + "/rep");
            Daemon d;
            d.pid = bench::spawn({bin + "/fovead", "--config", dir + "/replay.toml", "--runtime-dir", dir + "/rep", "--quiet"});
            auto c = wait_client(dir + "/rep");
            for (const char* derived : {"gaze.filtered", "gaze.3d", "events", "metrics", "gaze.predicted"})
                c->subscribe(c->stream(derived)); // the whole stage graph runs, as under a recorder
            for (int i = 0; i < 100 && nlohmann::json::parse(c->control(R"({"cmd":"devices"})"))["devices"][0]["message"] !=
                                           "paused: send \"play\"";
                 ++i)
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            const auto t1 = std::chrono::steady_clock::now();
            c->control(R"({"cmd":"device","name":"replay","send":"play"})");
            while (nlohmann::json::parse(c->control(R"({"cmd":"devices"})"))["devices"][0]["message"] != "replay finished")
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
            const uint64_t n = c->streams().at(0).published;
            out["replay_fast"] = {{"samples", n}, {"seconds", std::round(wall * 1000) / 1000},
                                  {"samples_per_s", std::round(double(n) / wall)},
                                  {"daemon_peak_rss_mb", peak_rss_mb(d.pid)},
                                  {"note", "every derived stage running; end seen by 2 ms polling of the device state"}};
        }
        fs::remove_all(dir);
        std::time_t now = std::time(nullptr);
        char date[32];
        std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
        out["meta"] = {{"rate_hz", rate}, {"seconds", seconds}, {"date", date}, {"tmp", "/tmp"}};
        std::printf("%s\n", out.dump(compact ? -1 : 2).c_str());
        return 0;
    } catch (const std::exception& e) {
        std::printf("%s\n", json{{"error", e.what()}}.dump().c_str());
        return 1;
    }
}

// Emulator -> client latency through a real pty. A writer thread stands in
// for the emulator: every 1/rate s it writes one ISCAN record whose words
// carry a sequence number, noting CLOCK_MONOTONIC just before write(). Three
// receivers, one after another: (a) a plain poll+read of the slave (the pty
// itself), (b) the ISCAN adaptor in-process, stamped in its SampleSink, (c) a
// real fovead owning the slave, read by a shared-memory client waiting on
// the gaze stream's futex. The daemon's share is (c) minus (a); fovead's own
// histograms split it into read -> record in the ring and read -> after the
// wakes and the stage graph. keep_awake: the CPUs are kept out of idle during
// every path (bench/common/keep_awake.h).
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bench_devices.h"
#include "fovea/fovea.hpp"
#include "harness.h"
#include "iscan/codec.h"
#include "keep_awake.h"
#include "paced_stats.h"
#include "foundation/clock.h"
#include "pty.h"
#include "serial_port.h"
#include "stats.h"

namespace fovea::bench {
namespace {

struct Writer {
    sim::Pty pty;
    std::vector<int64_t> t_write;
    std::atomic<bool> stop{false};
    std::thread th;
    explicit Writer(const std::string& link) : pty(link) { pty.open(); }
    void start(int samples, double rate_hz, int64_t delay_ns) {
        t_write.assign(size_t(samples), 0);
        th = std::thread([=, this] {
            sleep_for_ns(delay_ns);
            int64_t period = int64_t(1e9 / rate_hz), next = mono_ns();
            for (int k = 0; k < samples && !stop; ++k) {
                sleep_until_ns(next);
                next += period;
                int16_t w[2] = {int16_t(1 + k % 30000), int16_t(1 + k / 30000)};
                uint8_t b[6];
                iscan::encode(w, b);
                t_write[size_t(k)] = mono_ns();
                pty.write_all(b, sizeof b);
            }
        });
    }
    void join() {
        if (th.joinable()) th.join();
    }
    static int seq_of(double x, double y) { return int(x) - 1 + (int(y) - 1) * 30000; }
};

nlohmann::json plain_read(int samples, double rate, const std::string& link) {
    Writer w(link);
    SerialPort p(link, SerialSettings{});
    std::vector<double> us;
    w.start(samples, rate, 50'000'000);
    iscan::Decoder d(2);
    uint8_t buf[256];
    int64_t end = mono_ns() + int64_t(samples / rate * 1e9) + 2'000'000'000;
    int got = 0;
    while (got < samples && mono_ns() < end) {
        int64_t t = 0;
        size_t n = p.read(buf, 50, &t);
        d.feed({buf, n}, t, [&](const iscan::Record& r) {
            int k = Writer::seq_of(r.w[0], r.w[1]);
            if (k >= 0 && k < samples && w.t_write[size_t(k)]) us.push_back(double(t - w.t_write[size_t(k)]) / 1e3);
            ++got;
        });
    }
    w.stop = true;
    w.join();
    return summary_us(us);
}

nlohmann::json adaptor_path(int samples, double rate, const std::string& link) {
    Writer w(link);
    auto a = sim::make_adaptor(fmt::format(
        "{{driver=\"iscan\", path=\"{}\", words=[\"por_h\",\"por_v\"], start_byte=-1, stop_byte=-1, rate_hz={}}}", link, rate));
    std::vector<double> total, adaptor_only;
    total.reserve(size_t(samples));
    adaptor_only.reserve(size_t(samples));
    sim::JsonSink sink;
    sink.record_lines = false;
    sink.on_gaze = [&](const fovea_gaze_sample& s) {
        int64_t now = mono_ns();
        int k = Writer::seq_of(s.eye[1].x_px, s.eye[1].y_px);
        if (k >= 0 && k < samples && w.t_write[size_t(k)]) {
            total.push_back(double(now - w.t_write[size_t(k)]) / 1e3);
            adaptor_only.push_back(double(now - s.h.t_host_ns) / 1e3);
        }
    };
    std::atomic<bool> stop{false};
    a->open();
    std::thread th([&] { a->run(sink, stop); });
    w.start(samples, rate, 50'000'000);
    w.join();
    sleep_for_ns(100'000'000);
    stop = true;
    th.join();
    return {{"write_to_sample", summary_us(total)}, {"read_to_sample", summary_us(adaptor_only)}};
}

// Percentiles of one of fovead's sparse histograms [[upper_ns, count], ...]
// (bucket upper bounds, µs).
nlohmann::json hist_percentiles(const nlohmann::json& h) {
    double total = 0;
    for (auto& b : h) total += b[1].get<double>();
    auto pct = [&](double p) {
        double acc = 0;
        for (auto& b : h)
            if ((acc += b[1].get<double>()) >= p / 100 * total) return b[0].get<double>() / 1e3;
        return double(NAN);
    };
    return {{"n", total}, {"p50_us_le", pct(50)}, {"p90_us_le", pct(90)}, {"p99_us_le", pct(99)}};
}

// fovead's own per-sample histograms, from the control socket's status:
// read -> published and through the graph, and read -> record in the ring.
nlohmann::json daemon_pipeline(const std::string& runtime) {
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::string p = runtime + "/control";
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", p.c_str());
    nlohmann::json out = {{"error", "no control socket"}};
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
        std::string req = "{\"cmd\":\"status\"}\n", buf;
        (void)!write(fd, req.data(), req.size());
        char b[65536];
        ssize_t n;
        while (buf.find('\n') == std::string::npos && (n = read(fd, b, sizeof b)) > 0) buf.append(b, size_t(n));
        try {
            auto dev = nlohmann::json::parse(buf.substr(0, buf.find('\n')))["devices"][0];
            out = hist_percentiles(dev["pipeline_hist"]);
            out["read_to_visible"] = hist_percentiles(dev["visible_hist"]);
        } catch (const std::exception& e) {
            out = {{"error", e.what()}};
        }
    }
    close(fd);
    return out;
}

// shm_config: the [shm] table of fovead's config ("" = the defaults); paced:
// the client waits with fovea_wait_paced (a timer, no wake owed) instead of
// the futex.
nlohmann::json daemon_path(int samples, double rate, const std::string& link, const std::string& bin_dir,
                           const std::string& shm_config, bool paced = false) {
    std::string fovead = bin_dir + "/fovead";
    if (!std::filesystem::exists(fovead)) return {{"skipped", "no fovead beside this program"}};
    Writer w(link);
    std::string dir = fmt::format("/tmp/fovea-bench-devices-{}", getpid());
    std::filesystem::create_directories(dir);
    std::string cfg = dir + "/fovead.toml";
    std::ofstream(cfg) << fmt::format(
        "[[device]]\nname = \"iscan\"\ndriver = \"iscan\"\npath = \"{}\"\nwords = [\"por_h\", \"por_v\"]\n"
        "start_byte = -1\nstop_byte = -1\nrate_hz = {}\n{}",
        link, rate, shm_config);
    pid_t pid = fork();
    if (pid == 0) {
        std::string log = dir + "/fovead.log";
        FILE* f = fopen(log.c_str(), "w");
        if (f) dup2(fileno(f), 1), dup2(fileno(f), 2);
        execl(fovead.c_str(), fovead.c_str(), "--config", cfg.c_str(), "--runtime-dir", (dir + "/run").c_str(), nullptr);
        _exit(127);
    }
    std::vector<double> us;
    nlohmann::json out;
    try {
        std::unique_ptr<Client> c;
        for (int i = 0; i < 600 && !c; ++i) {
            try {
                c = std::make_unique<Client>(dir + "/run");
            } catch (const std::exception&) {
                sleep_for_ns(25'000'000);
            }
        }
        if (!c) throw std::runtime_error("fovead did not start within 15 s");
        auto r = c->reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
        std::vector<fovea_gaze_sample> buf(64);
        w.start(samples, rate, 300'000'000);
        int64_t end = mono_ns() + int64_t(samples / rate * 1e9) + 3'000'000'000;
        while (mono_ns() < end && us.size() < size_t(samples)) {
            // Not spin: on a 2-core host a spinning reader starves the daemon.
            const auto slice = std::chrono::milliseconds(100);
            if (!(paced ? r.wait_paced(slice) : r.wait(slice))) continue;
            int64_t now = mono_ns();
            for (auto& s : r.read_new(buf)) {
                int k = Writer::seq_of(s.eye[1].x_px, s.eye[1].y_px);
                if (k >= 0 && k < samples && w.t_write[size_t(k)]) us.push_back(double(now - w.t_write[size_t(k)]) / 1e3);
            }
        }
        out = summary_us(us);
        out["fovead_pipeline_read_to_publish"] = daemon_pipeline(dir + "/run");
        if (paced) out["paced"] = paced_json(r.paced_stats());
    } catch (const std::exception& e) {
        out = {{"error", e.what()}};
    }
    w.stop = true;
    w.join();
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
    std::filesystem::remove_all(dir);
    return out;
}

} // namespace

nlohmann::json pty_latency(int samples, double rate, const std::string& bin_dir, Awake keep_awake) {
    std::string link = fmt::format("/tmp/fovea-bench-pty-{}", getpid());
    KeepAwake awake(keep_awake);
    nlohmann::json out;
    out["rate_hz"] = rate;
    out["keep_awake"] = to_string(keep_awake);
    out["pty_write_to_read"] = plain_read(samples, rate, link);
    out["adaptor_in_process"] = adaptor_path(samples, rate, link);
    out["fovead_shm_client"] = daemon_path(samples, rate, link, bin_dir, "");
    // The same with protocol 1.0's wake rule (a FUTEX_WAKE per publish on
    // every stream), the "before" of counted waits, in the same run.
    out["fovead_shm_client_wake_every_publish"] =
        daemon_path(samples, rate, link, bin_dir, "[shm]\nunannounced_wake_us = 0\n");
    // A paced client (fovea_wait_paced) sleeps on a timer: no wake is owed to
    // it, so fovead's read -> publish has no wake-up syscall in it.
    out["fovead_shm_client_paced"] = daemon_path(samples, rate, link, bin_dir, "", true);
    if (out["fovead_shm_client"].contains("p99_us")) {
        auto& d = out["fovead_shm_client"];
        auto& p = out["pty_write_to_read"];
        // Differences of separate runs: host stalls make the p99 difference noisy.
        out["daemon_adds_us"] = {{"p50", std::round((d["p50_us"].get<double>() - p["p50_us"].get<double>()) * 100) / 100},
                                 {"p99", std::round((d["p99_us"].get<double>() - p["p99_us"].get<double>()) * 100) / 100},
                                 {"target_p99", 10},
                                 {"note", "fovead shm client minus plain pty read, separate runs"}};
    }
    return out;
}

} // namespace fovea::bench

// fovea replay SESSION.xdf: republishes a recording through a daemon of its
// own (the xdf_replay source; derived streams are recomputed), with a
// progress bar, so clients and fovea-view run against it as against live
// devices (docs/sessions.md).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "options.h"
#include "fovea/fovea.hpp"
#include "sessions/replay/replay_config.h"

#include <nlohmann/json.hpp>

extern char** environ;

namespace fovea::cli {

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::string fovead_path() {
    const std::string here = self_dir() + "/fovead";
    return std::filesystem::exists(here) ? here : "fovead";
}

pid_t spawn_daemon(const std::string& config, const std::string& runtime_dir) {
    std::string prog = fovead_path(), c = "--config", r = "--runtime-dir";
    std::string cfg = config, rd = runtime_dir;
    std::vector<char*> argv{prog.data(), c.data(), cfg.data()};
    if (!rd.empty()) argv.insert(argv.end(), {r.data(), rd.data()});
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawnp(&pid, prog.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
        throw std::runtime_error("cannot start " + prog);
    return pid;
}

// The replay daemon's control socket answers, or it exited (its own error is on stderr).
std::unique_ptr<Client> connect(pid_t pid, const std::string& runtime_dir) {
    for (int i = 0; i < 200; ++i) {
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid)
            throw std::runtime_error("the replay daemon exited (its error is above)");
        try {
            return std::make_unique<Client>(runtime_dir);
        } catch (const std::exception&) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
    throw std::runtime_error("the replay daemon did not answer within 10 s");
}

void bar(double frac, double t, double total, bool tty, const char* state) {
    const int w = 40, fill = int(frac * w + 0.5);
    std::string b(size_t(fill), '=');
    b.resize(size_t(w), ' ');
    std::fprintf(stderr, "%s[%s] %3.0f%%  %.1f / %.1f s  %s%s", tty ? "\r\033[K" : "", b.c_str(), frac * 100, t, total,
                 state, tty ? "" : "\n");
}

std::string fmt_speed(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%gx", x);
    return b;
}

} // namespace

int cmd_replay(const Args& a) {
    Options o(a);
    const auto file = o.positional(0);
    if (!file) {
        std::fprintf(stderr, "usage: fovea replay SESSION.xdf [--speed N | --fast] [--loop] [--paused] [--keep] "
                             "[--udp-port P]\n");
        return 2;
    }
    sessions::ReplaySettings s;
    try {
        s.path = std::filesystem::absolute(*file).string();
        s.speed = o.flag("--fast") ? 0 : o.number("--speed", 1);
        if (s.speed < 0 || s.speed > 1000) throw std::invalid_argument("--speed must be 0 (as fast as possible) to 1000");
        s.udp_port = int(o.number("--udp-port", 0));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea replay: %s\n", e.what());
        return 2;
    }
    s.loop = o.flag("--loop");
    s.paused = o.flag("--paused");
    const bool keep = o.flag("--keep") || s.loop;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    const bool tty = isatty(STDERR_FILENO);
    pid_t pid = -1;
    int rc = 0;
    const auto dir = std::filesystem::temp_directory_path() / ("fovea-replay-" + std::to_string(getpid()));
    try {
        const xdf::Outline rec = xdf::read_outline(s.path); // one pass; the samples stay in the file
        for (const std::string& p : rec.problems)
            std::fprintf(stderr, "fovea replay: warning: %s: %s; replaying what comes before it\n", s.path.c_str(),
                         p.c_str());
        const xdf::StreamOutline* src = rec.find("gaze") ? rec.find("gaze") : rec.find("head");
        if (!src)
            throw std::runtime_error(s.path + ": the recording has no \"gaze\" or \"head\" stream to replay (it has: " +
                                     rec.stream_names() + ")");
        if (src->samples == 0) throw std::runtime_error(s.path + ": stream \"" + src->header.name + "\" holds no samples");
        const uint64_t total = src->samples;
        const double span = src->t_max - src->t_min;

        std::filesystem::create_directories(dir);
        const std::string config = (dir / "fovead.toml").string();
        std::ofstream(config) << sessions::replay_config(rec, s);
        pid = spawn_daemon(config, o.runtime_dir());
        auto client = connect(pid, o.runtime_dir());
        const uint32_t id = client->stream(src->header.name);
        const auto status = nlohmann::json::parse(client->control(R"({"cmd":"status"})"));
        std::fprintf(stderr, "fovea replay: %s at %s through fovead pid %d (runtime %s, udp port %d)%s\n",
                     s.path.c_str(), s.speed == 0 ? "full speed" : fmt_speed(s.speed).c_str(), int(pid),
                     status["daemon"]["runtime_dir"].get<std::string>().c_str(),
                     status["udp"].value("port", 0), s.paused ? "; paused until the device gets \"play\"" : "");
        auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
        bool finished = false;
        while (!g_stop) {
            int st = 0;
            if (waitpid(pid, &st, WNOHANG) == pid) {
                pid = -1;
                throw std::runtime_error("the replay daemon exited during the replay");
            }
            const uint64_t done = client->streams().at(id).published;
            const auto devs = nlohmann::json::parse(client->control(R"({"cmd":"devices"})"));
            const std::string msg = devs["devices"].at(0).value("message", "");
            finished = msg == "replay finished";
            const auto now = std::chrono::steady_clock::now();
            if (now - last >= std::chrono::milliseconds(tty ? 100 : 1000) || finished) {
                const double frac = s.loop ? double(done % total) / double(total)
                                           : std::min(1.0, double(done) / double(total));
                bar(frac, frac * span, span, tty, msg.c_str());
                last = now;
            }
            if (finished && !keep) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        if (tty) std::fprintf(stderr, "\n");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%sfovea replay: %s\n", tty ? "\n" : "", e.what());
        rc = 1;
    }
    if (pid > 0) {
        kill(pid, SIGTERM);
        int st = 0;
        waitpid(pid, &st, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec); // the replay daemon's configuration
    return rc;
}

} // namespace fovea::cli

// fovea record OUT.xdf [STREAM,...]: records streams to XDF (docs/sessions.md)
// with progress and size on the terminal until Ctrl-C, --seconds or the daemon goes.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "options.h"
#include "sessions/record/recorder.h"

namespace fovea::cli {

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    size_t start = 0;
    while (start <= s.size()) {
        const size_t end = s.find(',', start);
        std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
        if (!part.empty()) out.push_back(part);
        if (end == std::string::npos) break;
        start = end + 1;
    }
    return out;
}

std::string size_text(double bytes) {
    char b[32];
    if (bytes < 1 << 20) std::snprintf(b, sizeof b, "%.1f KiB", bytes / 1024);
    else std::snprintf(b, sizeof b, "%.1f MiB", bytes / (1 << 20));
    return b;
}

void print_progress(const sessions::RecordProgress& p, bool tty, bool final) {
    uint64_t total = 0, lost = 0;
    std::string per;
    for (const auto& s : p.streams) {
        total += s.samples;
        lost += s.lost;
        per += (per.empty() ? "" : ", ") + s.name + " " + std::to_string(s.samples);
    }
    std::fprintf(stderr, "%s%6.1f s  %llu samples (%s)  %s on disk%s%s%s", tty && !final ? "\r\033[K" : "",
                 p.seconds, (unsigned long long)total, per.c_str(), size_text(double(p.bytes_on_file)).c_str(),
                 lost ? ("  " + std::to_string(lost) + " lost").c_str() : "",
                 p.disk_error.empty() ? "" : ("  DISK ERROR: " + p.disk_error + " (retrying, " +
                                              size_text(double(p.bytes_buffered)) + " held in memory)").c_str(),
                 tty && !final ? "" : "\n");
}

} // namespace

int cmd_record(const Args& a) {
    Options o(a);
    const auto out = o.positional(0);
    if (!out) {
        std::fprintf(stderr, "usage: fovea record OUT.xdf [STREAM[,STREAM...]] [--seconds S] [--flush-ms N] "
                             "[--no-sync]\n  (no STREAM: every stream of the daemon)\n");
        return 2;
    }
    sessions::RecordOptions opt;
    opt.path = *out;
    if (auto names = o.positional(1)) opt.streams = split(*names);
    double seconds = 0;
    try {
        seconds = o.number("--seconds", 0);
        opt.flush_interval = std::chrono::milliseconds(long(o.number("--flush-ms", 50)));
        if (opt.flush_interval.count() < 1 || opt.flush_interval.count() > 100)
            throw std::invalid_argument("--flush-ms must be 1..100 (chunks reach the disk at least every 100 ms)");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea record: %s\n", e.what());
        return 2;
    }
    opt.sync = !o.flag("--no-sync");
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    const bool tty = isatty(STDERR_FILENO);
    try {
        Client c(o.runtime_dir());
        sessions::Recorder rec(c, opt);
        for (const std::string& s : rec.not_recorded())
            std::fprintf(stderr, "fovea record: not recording %s: no XDF channel layout for it yet\n", s.c_str());
        std::fprintf(stderr, "fovea record: recording to %s (Ctrl-C stops)\n", opt.path.c_str());
        auto last_print = std::chrono::steady_clock::now();
        bool alive = true;
        while (!g_stop && alive) {
            alive = rec.step(10);
            const auto p = rec.progress();
            if (seconds > 0 && p.seconds >= seconds) break;
            const auto now = std::chrono::steady_clock::now();
            if (now - last_print >= std::chrono::milliseconds(tty ? 250 : 1000)) {
                print_progress(p, tty, false);
                last_print = now;
            }
        }
        rec.finish();
        if (tty) std::fprintf(stderr, "\r\033[K");
        print_progress(rec.progress(), tty, true);
        if (!alive) std::fprintf(stderr, "fovea record: the daemon went away; the file is closed and complete\n");
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\nfovea record: %s\n", e.what());
        return 1;
    }
}

} // namespace fovea::cli

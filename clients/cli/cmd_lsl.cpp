// fovea lsl STREAM[,STREAM...]: LSL outlets for Fovea streams until Ctrl-C
// (docs/sessions.md, "LSL outlets").
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "options.h"
#include "sessions/lsl/outlets.h"

namespace fovea::cli {

namespace {
volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
} // namespace

int cmd_lsl(const Args& a) {
    Options o(a);
    const auto names = o.positional(0);
    if (!names) {
        std::fprintf(stderr, "usage: fovea lsl STREAM[,STREAM...] [--seconds S] [--prefix P]\n"
                             "  LSL stream name = P + STREAM (P defaults to \"fovea.\"); liblsl from $FOVEA_LIBLSL,\n"
                             "  the loader path or the pylsl wheel in build/venv\n");
        return 2;
    }
    lsl::OutletOptions opt;
    for (size_t start = 0; start <= names->size();) {
        const size_t end = names->find(',', start);
        std::string n = names->substr(start, end == std::string::npos ? std::string::npos : end - start);
        if (!n.empty()) opt.streams.push_back(n);
        if (end == std::string::npos) break;
        start = end + 1;
    }
    opt.name_prefix = o.value("--prefix").value_or("fovea.");
    double seconds = 0;
    try {
        seconds = o.number("--seconds", 0);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea lsl: %s\n", e.what());
        return 2;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    try {
        const lsl::LibLsl& lib = lsl::load_liblsl(self_dir());
        Client c(o.runtime_dir());
        lsl::Outlets outlets(c, lib, opt);
        std::fprintf(stderr, "fovea lsl: liblsl %d from %s\n", lib.library_version(), lib.path.c_str());
        for (const auto& s : outlets.stats())
            std::fprintf(stderr, "fovea lsl: outlet %s%s (source_id %s)\n", opt.name_prefix.c_str(), s.name.c_str(),
                         s.source_id.c_str());
        std::fflush(stderr);
        const auto t0 = std::chrono::steady_clock::now();
        auto last = t0;
        while (!g_stop) {
            if (!outlets.step(10)) {
                std::fprintf(stderr, "fovea lsl: the daemon went away\n");
                break;
            }
            const auto now = std::chrono::steady_clock::now();
            if (seconds > 0 && std::chrono::duration<double>(now - t0).count() >= seconds) break;
            if (now - last >= std::chrono::seconds(5)) {
                std::string line;
                for (const auto& s : outlets.stats())
                    line += " " + s.name + " " + std::to_string(s.pushed) + (s.lost ? " (" + std::to_string(s.lost) + " lost)" : "");
                std::fprintf(stderr, "fovea lsl: pushed%s\n", line.c_str());
                last = now;
            }
        }
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea lsl: %s\n", e.what());
        return 1;
    }
}

} // namespace fovea::cli

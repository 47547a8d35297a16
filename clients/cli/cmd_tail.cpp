// fovea tail STREAM: live records of one or more streams (comma-separated),
// read from shared memory after declaring the need.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "fovea/fovea.hpp"
#include "options.h"
#include "record_format.h"

namespace fovea::cli {

namespace {
volatile sig_atomic_t g_stop = 0;
void on_sigint(int) { g_stop = 1; }
} // namespace

int cmd_tail(const Args& a) {
    Options o(a);
    auto names = o.positional();
    if (!names) {
        std::fprintf(stderr, "usage: fovea tail STREAM[,STREAM...] [--json] [--count N] [--seconds S]\n");
        return 2;
    }
    const bool json = o.flag("--json");
    double seconds = 0, count = 0;
    try {
        seconds = o.number("--seconds", 0);
        count = o.number("--count", 0);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea tail: %s\n", e.what());
        return 2;
    }
    signal(SIGINT, on_sigint);
    signal(SIGTERM, on_sigint);
    try {
        Client c(o.runtime_dir());
        struct Tail {
            uint32_t id;
            std::string name;
            fovea_reader* r;
        };
        std::vector<Tail> tails;
        size_t start = 0;
        while (start <= names->size()) {
            size_t end = names->find(',', start);
            std::string n = names->substr(start, end == std::string::npos ? std::string::npos : end - start);
            uint32_t id = c.stream(n);
            c.subscribe(id);
            fovea_reader* r = nullptr;
            detail::check(fovea_reader_open(c.get(), id, &r));
            tails.push_back({id, n, r});
            if (end == std::string::npos) break;
            start = end + 1;
        }
        auto t0 = std::chrono::steady_clock::now();
        uint64_t printed = 0, lost = 0;
        alignas(8) uint8_t buf[64 * 256];
        while (!g_stop) {
            if (seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= seconds)
                break;
            fovea_wait(tails[0].r, 100); // first stream paces; the others are polled
            for (auto& t : tails) {
                size_t n = 0;
                detail::check(fovea_read_new(t.r, buf, sizeof buf, &n, &lost));
                size_t rs = fovea_reader_record_size(t.r);
                for (size_t i = 0; i < n; ++i) {
                    const void* rec = buf + i * rs;
                    if (json) {
                        auto j = record_json(t.id, rec);
                        j["stream"] = t.name;
                        std::printf("%s\n", j.dump().c_str());
                    } else {
                        std::printf("%s\n", record_line(t.id, rec).c_str());
                    }
                    if (count > 0 && ++printed >= uint64_t(count)) g_stop = 1;
                    if (g_stop) break;
                }
            }
            std::fflush(stdout);
        }
        for (auto& t : tails) fovea_reader_close(t.r);
        if (lost) std::fprintf(stderr, "fovea tail: %llu record(s) lost (reader too slow)\n", (unsigned long long)lost);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea tail: %s\n", e.what());
        return 1;
    }
}

} // namespace fovea::cli

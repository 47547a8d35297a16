// fovea tail STREAM: live records of one or more streams (comma-separated),
// read from shared memory after declaring the need, or with --udp HOST[:PORT]
// subscribed over UDP by name (a client on another host).
#include <poll.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "fovea/fovea.hpp"
#include "options.h"
#include "record_format.h"

namespace fovea::cli {

namespace {
volatile sig_atomic_t g_stop = 0;
void on_sigint(int) { g_stop = 1; }

// Prints one record; false once --count records are out.
class Printer {
public:
    Printer(bool json, double count) : json_(json), count_(count) {}
    bool print(uint32_t id, const std::string& name, const void* rec) {
        if (json_) {
            auto j = record_json(id, rec);
            j["stream"] = name;
            std::printf("%s\n", j.dump().c_str());
        } else {
            std::printf("%s\n", record_line(id, rec).c_str());
        }
        return !(count_ > 0 && ++printed_ >= uint64_t(count_));
    }

private:
    bool json_;
    double count_;
    uint64_t printed_ = 0;
};

std::vector<std::string> split_names(const std::string& names) {
    std::vector<std::string> out;
    size_t start = 0;
    for (;;) {
        const size_t end = names.find(',', start);
        out.push_back(names.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos) return out;
        start = end + 1;
    }
}

bool past(std::chrono::steady_clock::time_point t0, double seconds) {
    return seconds > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= seconds;
}

// Over UDP: the subscription is the need. One subscriber per name, so each
// record is labelled by the name it was asked for whatever id a daemon
// generation gives that stream.
uint64_t tail_udp(const std::string& where, const std::vector<std::string>& names, double seconds, Printer& out) {
    const auto [host, port] = udp_address(where);
    fovea_udp_config cfg{};
    cfg.host = host.c_str();
    cfg.port = port;
    std::vector<UdpSubscriber> subs;
    std::vector<pollfd> fds;
    for (const auto& n : names) {
        subs.push_back(UdpSubscriber::by_name(cfg, {n}));
        fds.push_back({fovea_udp_fd(subs.back().get()), POLLIN, 0});
    }
    const auto t0 = std::chrono::steady_clock::now();
    while (!g_stop && !past(t0, seconds)) {
        poll(fds.data(), fds.size(), 100);
        for (size_t k = 0; k < subs.size() && !g_stop; ++k) // every one, each 100 ms at least: leases renew
            while (auto b = subs[k].recv(std::chrono::milliseconds(0))) {
                const size_t rs = fovea_record_size(reinterpret_cast<const fovea_record_header*>(b->data)->type);
                for (size_t i = 0; i < b->count && rs && !g_stop; ++i)
                    if (!out.print(b->stream, names[k], b->data + i * rs)) g_stop = 1;
                if (g_stop) break;
            }
        std::fflush(stdout);
    }
    uint64_t lost = 0;
    for (const auto& s : subs) lost += s.lost();
    return lost;
}

uint64_t tail_shm(const std::string& runtime_dir, const std::vector<std::string>& names, double seconds, Printer& out) {
    Client c(runtime_dir);
    struct Tail {
        uint32_t id;
        std::string name;
        fovea_reader* r;
    };
    std::vector<Tail> tails;
    for (const auto& n : names) {
        uint32_t id = c.stream(n);
        c.subscribe(id);
        fovea_reader* r = nullptr;
        detail::check(fovea_reader_open(c.get(), id, &r));
        tails.push_back({id, n, r});
    }
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t lost = 0;
    alignas(8) uint8_t buf[64 * 256];
    while (!g_stop && !past(t0, seconds)) {
        fovea_wait(tails[0].r, 100); // first stream paces; the others are polled
        for (auto& t : tails) {
            size_t n = 0;
            detail::check(fovea_read_new(t.r, buf, sizeof buf, &n, &lost));
            const size_t rs = fovea_reader_record_size(t.r);
            for (size_t i = 0; i < n && !g_stop; ++i)
                if (!out.print(t.id, t.name, buf + i * rs)) g_stop = 1;
        }
        std::fflush(stdout);
    }
    for (auto& t : tails) fovea_reader_close(t.r);
    return lost;
}

} // namespace

int cmd_tail(const Args& a) {
    Options o(a);
    auto names = o.positional();
    if (!names) {
        std::fprintf(stderr, "usage: fovea tail STREAM[,STREAM...] [--udp HOST[:PORT]] [--json] [--count N] [--seconds S]\n");
        return 2;
    }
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
        Printer out(o.flag("--json"), count);
        const auto udp = o.value("--udp");
        const uint64_t lost = udp ? tail_udp(*udp, split_names(*names), seconds, out)
                                  : tail_shm(o.runtime_dir(), split_names(*names), seconds, out);
        if (lost)
            std::fprintf(stderr, "fovea tail: %llu %s lost\n", (unsigned long long)lost,
                         udp ? "datagram(s)" : "record(s) (reader too slow)");
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea tail: %s\n", e.what());
        return 1;
    }
}

} // namespace fovea::cli

// Clock sync over UDP: the client half of the NTP-style exchange
// (docs/protocol.md §5.1). Its own socket, so it never mixes with a
// fovea_udp's data; the arithmetic is clock_fit.cpp's.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <new>

#include "client.h"
#include "clock_fit.h"
#include "error.h"
#include "udp_socket.h"

using namespace fovea::client;

struct fovea_clock_sync {
    int fd = -1;
    std::string where;       // host:port, for messages
    uint32_t probes = 8, interval_ms = 2, timeout_ms = 200, history = 32;
    int64_t (*clock)(void*) = nullptr;
    void* clock_ctx = nullptr;
    uint64_t nonce = 0;
    std::deque<ClockPoint> runs;
    fovea_clock_estimate est{};
    bool have = false;

    int64_t now() const { return clock ? clock(clock_ctx) : mono_ns(); }
};

namespace {

enum class Probe { answered, timeout, refused };

// One request, then its reply (or the timeout). Replies to earlier requests
// that arrive late are skipped: their t0 is not this one's.
Probe probe(fovea_clock_sync* s, Exchange* ex) {
    struct {
        fovea_dgram_header h;
        fovea_time_body b;
    } m{};
    m.h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_TIME_REQUEST);
    m.b.client_nonce = s->nonce;
    m.b.t0_client_ns = s->now();
    if (!udp_send(s->fd, &m, sizeof m)) return Probe::timeout;
    const int64_t until = mono_ns() + int64_t(s->timeout_ms) * 1'000'000;
    alignas(8) uint8_t buf[FOVEA_DGRAM_MAX];
    for (;;) {
        const int64_t left = until - mono_ns();
        if (left <= 0) return Probe::timeout;
        pollfd p{s->fd, POLLIN, 0};
        if (poll(&p, 1, int((left + 999'999) / 1'000'000)) <= 0) continue;
        const ssize_t n = recv(s->fd, buf, sizeof buf, 0);
        const int64_t t3 = s->now();
        fovea_dgram_header h;
        const void* body;
        size_t len;
        if (n < 0 || fovea_decode_datagram(buf, size_t(n), &h, &body, &len) != FOVEA_OK) continue;
        if (h.kind == FOVEA_DGRAM_ERROR) return Probe::refused; // a daemon that does not know the kind
        if (h.kind != FOVEA_DGRAM_TIME_REPLY) continue;
        fovea_time_body b;
        std::memcpy(&b, body, sizeof b);
        if (b.client_nonce != s->nonce || b.t0_client_ns != m.b.t0_client_ns) continue;
        *ex = {b.t0_client_ns, b.t1_daemon_ns, b.t2_daemon_ns, t3};
        return Probe::answered;
    }
}

} // namespace

extern "C" {

int fovea_clock_sync_open(fovea_clock_sync** out, const fovea_clock_config* cfg) {
    if (!out || !cfg) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *out = nullptr;
    if (cfg->size < sizeof(fovea_clock_config))
        return fail(FOVEA_ERR_ARGUMENT, "fovea_clock_config.size {} is too small (set it to sizeof)", cfg->size);
    auto* s = new (std::nothrow) fovea_clock_sync;
    if (!s) return fail(FOVEA_ERR_SYSTEM, "out of memory");
    if (cfg->probes) s->probes = std::min<uint32_t>(cfg->probes, 1000);
    if (cfg->interval_ms) s->interval_ms = cfg->interval_ms;
    if (cfg->timeout_ms) s->timeout_ms = cfg->timeout_ms;
    if (cfg->history) s->history = cfg->history;
    s->clock = cfg->clock;
    s->clock_ctx = cfg->clock_ctx;
    s->nonce = random_nonce();
    s->est.size = sizeof s->est;
    const int r = udp_connect(cfg->host, cfg->port, "clock sync", s->fd, s->where);
    if (r != FOVEA_OK) {
        fovea_clock_sync_close(s);
        return r;
    }
    *out = s;
    return FOVEA_OK;
}

void fovea_clock_sync_close(fovea_clock_sync* s) {
    if (!s) return;
    if (s->fd >= 0) close(s->fd);
    delete s;
}

int64_t fovea_clock_sync_now(const fovea_clock_sync* s) { return s ? s->now() : mono_ns(); }

int fovea_clock_sync_run(fovea_clock_sync* s, fovea_clock_estimate* out) {
    if (!s) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    ClockPoint best{};
    uint32_t answered = 0;
    for (uint32_t k = 0; k < s->probes; ++k) {
        if (k) usleep(s->interval_ms * 1000u);
        Exchange ex;
        const Probe r = probe(s, &ex);
        if (r == Probe::refused)
            return fail(FOVEA_ERR_DAEMON, "the daemon at {} refused the clock-sync request (a daemon before clock sync?)",
                        s->where);
        ClockPoint p;
        if (r != Probe::answered || !exchange_point(ex, &p)) continue;
        if (!answered++ || p.rtt_ns < best.rtt_ns) best = p; // the least-delayed exchange bounds best
    }
    if (!answered) return fail(FOVEA_ERR_NO_DAEMON, "no clock-sync reply from a Fovea daemon at {} ({} tries of {} ms)",
                               s->where, s->probes, s->timeout_ms);
    s->runs.push_back(best);
    while (s->runs.size() > s->history) s->runs.pop_front();
    fit_estimate(s->runs, answered, &s->est);
    s->have = true;
    return fovea_clock_sync_estimate(s, out);
}

int fovea_clock_sync_estimate(const fovea_clock_sync* s, fovea_clock_estimate* out) {
    if (!s) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (!s->have) return fail(FOVEA_ERR_NO_DATA, "no clock-sync run has succeeded yet");
    if (!out) return FOVEA_OK;
    if (out->size < sizeof(size_t)) return fail(FOVEA_ERR_ARGUMENT, "fovea_clock_estimate.size {} is too small", out->size);
    const size_t n = std::min(out->size, sizeof s->est);
    std::memcpy(reinterpret_cast<uint8_t*>(out) + sizeof(size_t), reinterpret_cast<const uint8_t*>(&s->est) + sizeof(size_t),
                n - sizeof(size_t));
    return FOVEA_OK;
}

} // extern "C"

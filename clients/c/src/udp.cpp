// UDP subscriber: subscribe with a lease, renew it at half-time, receive and
// validate data datagrams, and count losses from gaps in dgram_seq.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>
#include <random>

#include "client.h"
#include "error.h"

using namespace fovea::client;

struct fovea_udp {
    int fd = -1;
    fovea_udp_options opt{};
    uint64_t nonce = 0;
    uint32_t lease_ms = 5000;
    int64_t next_renew_ns = 0;
    uint64_t generation = 0;
    uint64_t expect[FOVEA_STREAM_COUNT] = {};
    bool seen[FOVEA_STREAM_COUNT] = {};
};

namespace {

int send_subscribe(fovea_udp* u) {
    struct {
        fovea_dgram_header h;
        fovea_subscribe_body b;
    } m{};
    m.h = fovea_dgram_header_make(FOVEA_DGRAM_SUBSCRIBE);
    m.b.stream_mask = u->opt.stream_mask;
    m.b.max_rate_hz = u->opt.max_rate_hz;
    m.b.batch = u->opt.batch;
    m.b.lease_ms = u->opt.lease_ms;
    m.b.client_nonce = u->nonce;
    if (send(u->fd, &m, sizeof m, 0) != ssize_t(sizeof m))
        return fail(FOVEA_ERR_SYSTEM, "udp subscribe send: {}", std::strerror(errno));
    // Renew at half the lease we asked for until an ACK tells us the granted one.
    u->next_renew_ns = mono_ns() + int64_t(u->lease_ms) * 500'000;
    return FOVEA_OK;
}

} // namespace

extern "C" {

int fovea_udp_open(fovea_udp** out, const fovea_udp_options* opt) {
    if (!out || !opt) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *out = nullptr;
    if (!opt->stream_mask || (opt->stream_mask >> FOVEA_STREAM_COUNT))
        return fail(FOVEA_ERR_ARGUMENT, "stream_mask {:#x} names no known stream", opt->stream_mask);
    auto* u = new (std::nothrow) fovea_udp;
    if (!u) return fail(FOVEA_ERR_SYSTEM, "out of memory");
    u->opt = *opt;
    if (!u->opt.lease_ms) u->opt.lease_ms = 5000;
    u->lease_ms = u->opt.lease_ms;
    u->nonce = std::random_device{}() | (uint64_t(std::random_device{}()) << 32);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(opt->port ? opt->port : FOVEA_UDP_DEFAULT_PORT);
    const char* host = opt->host ? opt->host : "127.0.0.1";
    if (inet_pton(AF_INET, host, &a.sin_addr) != 1) {
        delete u;
        return fail(FOVEA_ERR_ARGUMENT, "'{}' is not an IPv4 address", host);
    }
    u->fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    int rcvbuf = 1 << 20;
    setsockopt(u->fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    if (u->fd < 0 || connect(u->fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        int e = errno;
        fovea_udp_close(u);
        return fail(FOVEA_ERR_SYSTEM, "udp connect {}:{}: {}", host, ntohs(a.sin_port), std::strerror(e));
    }
    // Wait for the ACK (three tries, 300 ms each): a missing daemon is an error now.
    for (int attempt = 0; attempt < 3; ++attempt) {
        int r = send_subscribe(u);
        if (r != FOVEA_OK) {
            fovea_udp_close(u);
            return r;
        }
        int64_t until = mono_ns() + 300'000'000;
        for (;;) {
            int left = int((until - mono_ns()) / 1'000'000);
            if (left <= 0) break;
            pollfd p{u->fd, POLLIN, 0};
            if (poll(&p, 1, left) <= 0) continue;
            alignas(8) uint8_t buf[FOVEA_DGRAM_MAX];
            ssize_t n = recv(u->fd, buf, sizeof buf, 0);
            if (n < ssize_t(sizeof(fovea_dgram_header) + sizeof(fovea_ack_body))) continue;
            fovea_dgram_header h;
            fovea_ack_body b;
            std::memcpy(&h, buf, sizeof h);
            std::memcpy(&b, buf + sizeof h, sizeof b);
            if (h.magic != FOVEA_DGRAM_MAGIC || b.client_nonce != u->nonce) continue;
            if (h.kind == FOVEA_DGRAM_ERROR) {
                fovea_udp_close(u);
                return fail(FOVEA_ERR_DAEMON, "daemon refused the subscription (status {})", b.status);
            }
            if (h.kind == FOVEA_DGRAM_ACK) {
                u->lease_ms = b.lease_ms;
                u->generation = h.generation;
                u->next_renew_ns = mono_ns() + int64_t(b.lease_ms) * 500'000;
                *out = u;
                return FOVEA_OK;
            }
        }
    }
    fovea_udp_close(u);
    return fail(FOVEA_ERR_NO_DAEMON, "no answer from a Fovea daemon at {}:{}", host, ntohs(a.sin_port));
}

void fovea_udp_close(fovea_udp* u) {
    if (!u) return;
    if (u->fd >= 0) {
        fovea_dgram_header h = fovea_dgram_header_make(FOVEA_DGRAM_UNSUBSCRIBE);
        send(u->fd, &h, sizeof h, MSG_DONTWAIT);
        close(u->fd);
    }
    delete u;
}

int fovea_udp_fd(const fovea_udp* u) { return u ? u->fd : -1; }

int fovea_udp_recv(fovea_udp* u, void* records, size_t cap, uint32_t* stream_id, size_t* n,
                   uint64_t* lost, int timeout_ms) {
    if (!u || !records || !stream_id || !n) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *n = 0;
    const int64_t deadline = timeout_ms < 0 ? INT64_MAX : mono_ns() + int64_t(timeout_ms) * 1'000'000;
    alignas(8) uint8_t buf[FOVEA_DGRAM_MAX + 64];
    for (;;) {
        int64_t now = mono_ns();
        if (now >= u->next_renew_ns) {
            int r = send_subscribe(u);
            if (r != FOVEA_OK) return r;
        }
        if (now >= deadline) return fail(FOVEA_ERR_TIMEOUT, "no datagram within {} ms", timeout_ms);
        int64_t wait_ns = std::min(deadline, u->next_renew_ns) - now;
        pollfd p{u->fd, POLLIN, 0};
        int pr = poll(&p, 1, int((wait_ns + 999'999) / 1'000'000));
        if (pr <= 0) continue;
        ssize_t len = recv(u->fd, buf, sizeof buf, 0);
        if (len < 0) continue; // ICMP port unreachable while the daemon restarts
        fovea_dgram_header h;
        const void* payload;
        size_t body;
        int r = fovea_decode_datagram(buf, size_t(len), &h, &payload, &body);
        if (r != FOVEA_OK) return r; // the message names what was wrong; the next call goes on
        if (h.kind == FOVEA_DGRAM_ACK) {
            fovea_ack_body b;
            std::memcpy(&b, payload, sizeof b);
            u->lease_ms = b.lease_ms;
            u->next_renew_ns = mono_ns() + int64_t(b.lease_ms) * 500'000;
            continue;
        }
        if (h.kind != FOVEA_DGRAM_DATA) continue;
        if (body > cap) return fail(FOVEA_ERR_ARGUMENT, "buffer {} < {} bytes of records", cap, body);
        if (h.generation != u->generation) { // daemon restarted: sequences start over
            u->generation = h.generation;
            for (auto& s : u->seen) s = false;
        }
        if (u->seen[h.stream_id] && h.dgram_seq > u->expect[h.stream_id] && lost)
            *lost += h.dgram_seq - u->expect[h.stream_id];
        u->seen[h.stream_id] = true;
        u->expect[h.stream_id] = h.dgram_seq + 1;
        std::memcpy(records, payload, body);
        *stream_id = h.stream_id;
        *n = h.count;
        return FOVEA_OK;
    }
}

} // extern "C"

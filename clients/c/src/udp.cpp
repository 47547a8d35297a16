// UDP subscriber: subscribe with a lease, renew it at half-time, receive and
// validate data datagrams, and count losses from gaps in dgram_seq. Streams
// named by the caller are found in the daemon's stream table (udp_streams.h)
// for each daemon generation.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "client.h"
#include "error.h"
#include "udp_socket.h"
#include "udp_streams.h"

using namespace fovea::client;

struct fovea_udp {
    int fd = -1;
    std::string where;          // host:port, for messages
    uint32_t max_rate_hz = 0, batch = 0, lease_req_ms = 5000;
    std::vector<uint32_t> given_ids; // wanted by id or by classic name
    std::vector<std::string> names;  // wanted by any other name: looked up per daemon generation
    uint64_t resolved_generation = 0; // the generation whose ids `ids` holds for names
    uint64_t retired_generation = 0;  // the one before: its late datagrams are dropped, not looked up
    int64_t resolve_after_ns = 0;     // after a failed lookup, the next try
    std::vector<uint32_t> ids;  // wanted streams
    bool minor1 = false;        // subscribes in 1.1 (some id is not a classic stream)
    uint64_t nonce = 0;
    uint32_t lease_ms = 5000;
    int64_t next_renew_ns = 0;
    uint64_t generation = 0;
    std::vector<uint64_t> expect; // by stream id, up to the largest wanted
    std::vector<bool> seen;
    std::vector<bool> wanted;     // by stream id: data of any other id is not delivered
    uint64_t cookie = 0;        // from the daemon's CHALLENGE (§5.1): a daemon on another host wants it
    bool have_cookie = false;
};

namespace {

// 1.0 form when every id is classic (any daemon answers it), else 1.1 with
// the id list after the body.
// Renewals go out at half the lease: the one asked for until an ACK grants one.
int64_t half_lease_from_now(uint32_t lease_ms) { return mono_ns() + int64_t(lease_ms) * 500'000; }

// The lease an ACK of ours granted.
void grant(fovea_udp* u, uint32_t lease_ms) {
    u->lease_ms = lease_ms;
    u->next_renew_ns = half_lease_from_now(lease_ms);
}

int send_subscribe(fovea_udp* u) {
    alignas(8) uint8_t m[FOVEA_DGRAM_MAX];
    // With a cookie: SUBSCRIBE_COOKIE, the same body after the cookie, in the same minor.
    const uint8_t kind = u->have_cookie ? FOVEA_DGRAM_SUBSCRIBE_COOKIE : FOVEA_DGRAM_SUBSCRIBE;
    fovea_dgram_header h = u->minor1 ? fovea_dgram_header_make_1_1(kind) : fovea_dgram_header_make(kind);
    fovea_subscribe_body b{};
    for (uint32_t id : u->ids)
        if (id < 32) b.stream_mask |= 1u << id;
    b.max_rate_hz = u->max_rate_hz;
    b.batch = u->batch;
    b.lease_ms = u->lease_req_ms;
    b.client_nonce = u->nonce;
    size_t len = 0;
    std::memcpy(m, &h, sizeof h);
    len += sizeof h;
    if (u->have_cookie) {
        fovea_cookie_body c{u->cookie, 0};
        std::memcpy(m + len, &c, sizeof c);
        len += sizeof c;
    }
    std::memcpy(m + len, &b, sizeof b);
    len += sizeof b;
    if (u->minor1) {
        fovea_subscribe_ext ext{uint32_t(u->ids.size()), 0};
        std::memcpy(m + len, &ext, sizeof ext);
        len += sizeof ext;
        std::memcpy(m + len, u->ids.data(), u->ids.size() * 4);
        len += u->ids.size() * 4;
    }
    if (!udp_send(u->fd, m, len))
        return fail(FOVEA_ERR_SYSTEM, "udp subscribe send: {}", std::strerror(errno));
    // Renew at half the lease we asked for until an ACK tells us the granted one.
    u->next_renew_ns = half_lease_from_now(u->lease_ms);
    return FOVEA_OK;
}

// Subscribes to these ids from now on (the next SUBSCRIBE names them).
void set_ids(fovea_udp* u, std::vector<uint32_t> ids) {
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    u->ids = std::move(ids);
    u->minor1 = u->ids.back() >= FOVEA_STREAM_COUNT;
    u->expect.assign(size_t(u->ids.back()) + 1, 0);
    u->seen.assign(size_t(u->ids.back()) + 1, false);
    u->wanted.assign(size_t(u->ids.back()) + 1, false);
    for (uint32_t id : u->ids) u->wanted[id] = true;
}

// The ids of the wanted names in the daemon's current stream table, with the
// given ids: data of another generation must not be taken for ours.
int resolve(fovea_udp* u) {
    UdpStreamList list;
    std::vector<uint32_t> ids = u->given_ids;
    int r = udp_list_streams(u->fd, u->where, 300, list);
    if (r == FOVEA_OK) r = udp_resolve_names(list, u->names, ids);
    if (r != FOVEA_OK) return r;
    if (ids.size() > FOVEA_SUBSCRIBE_MAX_IDS)
        return fail(FOVEA_ERR_ARGUMENT, "{} streams: one subscription names at most {}", ids.size(),
                    FOVEA_SUBSCRIBE_MAX_IDS);
    set_ids(u, std::move(ids));
    if (list.generation != u->resolved_generation) u->retired_generation = u->resolved_generation;
    u->resolved_generation = list.generation;
    return FOVEA_OK;
}

// A datagram of a generation whose ids the names were not looked up in (the
// daemon restarted and may have renumbered its streams): look them up again
// and resubscribe. True when the datagram must be dropped.
bool stale_names(fovea_udp* u, const fovea_dgram_header& h, int& result) {
    result = FOVEA_OK;
    if (u->names.empty() || h.generation == u->resolved_generation) return false;
    if (h.generation == u->retired_generation) return true; // sent before the restart, arrived after
    const int64_t now = mono_ns();
    if (now < u->resolve_after_ns) return true;
    result = resolve(u);
    if (result != FOVEA_OK) {
        u->resolve_after_ns = half_lease_from_now(u->lease_ms); // retried at the next renewal
        return true;
    }
    result = send_subscribe(u);
    return true;
}

// A CHALLENGE of ours: keep its cookie, which the next SUBSCRIBE carries
// (sent at once by the caller). false if it is not for this subscription.
bool keep_cookie(fovea_udp* u, const void* body) {
    fovea_challenge_body c;
    std::memcpy(&c, body, sizeof c);
    if (c.client_nonce != u->nonce) return false;
    u->cookie = c.cookie;
    u->have_cookie = true;
    return true;
}

} // namespace

extern "C" {

int fovea_udp_open(fovea_udp** out, const fovea_udp_options* opt) {
    if (!out || !opt) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *out = nullptr;
    if (!opt->stream_mask || (opt->stream_mask >> FOVEA_STREAM_COUNT))
        return fail(FOVEA_ERR_ARGUMENT, "stream_mask {:#x} names no known stream", opt->stream_mask);
    uint32_t ids[FOVEA_STREAM_COUNT];
    size_t n = 0;
    for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i)
        if (opt->stream_mask & (1u << i)) ids[n++] = i;
    fovea_udp_config cfg{};
    cfg.size = sizeof cfg;
    cfg.host = opt->host;
    cfg.port = opt->port;
    cfg.max_rate_hz = opt->max_rate_hz;
    cfg.batch = opt->batch;
    cfg.lease_ms = opt->lease_ms;
    cfg.stream_ids = ids;
    cfg.stream_id_count = n;
    return fovea_udp_open_config(out, &cfg);
}

int fovea_udp_open_config(fovea_udp** out, const fovea_udp_config* given) {
    if (!out || !given) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *out = nullptr;
    // A caller's older, shorter struct is read up to its size (the rest stays
    // zero); a newer, longer one up to what this library knows.
    if (given->size < FOVEA_UDP_CONFIG_MIN_SIZE)
        return fail(FOVEA_ERR_ARGUMENT, "fovea_udp_config.size {} is too small (set it to sizeof)", given->size);
    fovea_udp_config cfg{};
    std::memcpy(&cfg, given, std::min(given->size, sizeof cfg));
    const fovea_udp_config* opt = &cfg;
    const size_t wanted = opt->stream_id_count + opt->stream_name_count;
    if ((opt->stream_id_count && !opt->stream_ids) || (opt->stream_name_count && !opt->stream_names) || wanted == 0 ||
        wanted > FOVEA_SUBSCRIBE_MAX_IDS)
        return fail(FOVEA_ERR_ARGUMENT, "stream_id_count {} + stream_name_count {} must be 1..{} (with their arrays)",
                    opt->stream_id_count, opt->stream_name_count, FOVEA_SUBSCRIBE_MAX_IDS);
    auto* u = new (std::nothrow) fovea_udp;
    if (!u) return fail(FOVEA_ERR_SYSTEM, "out of memory");
    if (opt->stream_id_count) u->given_ids.assign(opt->stream_ids, opt->stream_ids + opt->stream_id_count);
    for (size_t i = 0; i < opt->stream_name_count; ++i) {
        if (!opt->stream_names[i]) {
            delete u;
            return fail(FOVEA_ERR_ARGUMENT, "stream_names[{}] is NULL", i);
        }
        const std::string name = opt->stream_names[i];
        const uint32_t id = classic_stream_id(name); // the classic seven have their ids in every daemon
        if (id != UINT32_MAX) u->given_ids.push_back(id);
        else u->names.push_back(name);
    }
    u->max_rate_hz = opt->max_rate_hz;
    u->batch = opt->batch;
    u->lease_req_ms = opt->lease_ms ? opt->lease_ms : 5000;
    u->lease_ms = u->lease_req_ms;
    u->nonce = random_nonce();
    int r = udp_connect(opt->host, opt->port, "udp subscribe", u->fd, u->where);
    if (r == FOVEA_OK) {
        int rcvbuf = 1 << 20;
        setsockopt(u->fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
        if (u->names.empty()) set_ids(u, u->given_ids);
        else r = resolve(u);
    }
    if (r != FOVEA_OK) {
        fovea_udp_close(u);
        return r;
    }
    // Wait for the ACK (three tries, 300 ms each): a missing daemon is an error now.
    r = udp_exchange(u->fd, 3, 300, [u] { return send_subscribe(u); },
                     [u](const fovea_dgram_header& h, const void* body, size_t) -> int {
                         // A daemon on another host: prove our address, then the ACK.
                         if (h.kind == FOVEA_DGRAM_CHALLENGE) return keep_cookie(u, body) ? kAskAgain : kNotMine;
                         if (h.kind != FOVEA_DGRAM_ACK && h.kind != FOVEA_DGRAM_ERROR) return kNotMine;
                         fovea_ack_body b;
                         std::memcpy(&b, body, sizeof b);
                         if (b.client_nonce != u->nonce) return kNotMine;
                         if (h.kind == FOVEA_DGRAM_ERROR)
                             return fail(FOVEA_ERR_DAEMON, "daemon refused the subscription (status {})", b.status);
                         grant(u, b.lease_ms);
                         u->generation = h.generation;
                         return FOVEA_OK;
                     });
    if (r == FOVEA_OK) {
        *out = u;
        return FOVEA_OK;
    }
    const std::string where = u->where;
    fovea_udp_close(u);
    return r == FOVEA_ERR_TIMEOUT ? fail(FOVEA_ERR_NO_DAEMON, "no answer from a Fovea daemon at {}", where) : r;
}

void fovea_udp_close(fovea_udp* u) {
    if (!u) return;
    if (u->fd >= 0) {
        if (u->have_cookie) { // a daemon on another host drops only an unsubscribe that proves the address
            struct {
                fovea_dgram_header h;
                fovea_cookie_body c;
            } m{fovea_dgram_header_make_1_1(FOVEA_DGRAM_UNSUBSCRIBE), {u->cookie, 0}};
            udp_send(u->fd, &m, sizeof m, MSG_DONTWAIT);
        } else {
            fovea_dgram_header h = fovea_dgram_header_make(FOVEA_DGRAM_UNSUBSCRIBE);
            udp_send(u->fd, &h, sizeof h, MSG_DONTWAIT);
        }
        close(u->fd);
    }
    delete u;
}

int fovea_udp_fd(const fovea_udp* u) { return u ? u->fd : -1; }

uint64_t fovea_udp_generation(const fovea_udp* u) { return u ? u->generation : 0; }

int fovea_udp_recv(fovea_udp* u, void* records, size_t cap, uint32_t* stream_id, size_t* n,
                   uint64_t* lost, int timeout_ms) {
    if (!u || !records || !stream_id || !n) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *n = 0;
    const int64_t deadline = timeout_ms < 0 ? INT64_MAX : mono_ns() + int64_t(timeout_ms) * 1'000'000;
    alignas(8) uint8_t buf[FOVEA_DGRAM_MAX + 64];
    // Past the deadline (at once for timeout 0) what is already queued is still
    // read, up to a bound, so that a zero timeout means "without blocking".
    for (int after_deadline = 0;;) {
        int64_t now = mono_ns();
        if (now >= u->next_renew_ns) {
            int r = send_subscribe(u);
            if (r != FOVEA_OK) return r;
        }
        const bool late = now >= deadline;
        if (late && ++after_deadline > 64) return fail(FOVEA_ERR_TIMEOUT, "no datagram within {} ms", timeout_ms);
        // What is queued is read at once; poll only when nothing is (one
        // system call per datagram at high rates, not two).
        ssize_t len = recv(u->fd, buf, sizeof buf, MSG_DONTWAIT);
        if (len < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (late) return fail(FOVEA_ERR_TIMEOUT, "no datagram within {} ms", timeout_ms);
            pollfd p{u->fd, POLLIN, 0};
            poll(&p, 1, int((std::min(deadline, u->next_renew_ns) - now + 999'999) / 1'000'000));
            continue; // the renewal and the deadline are judged again
        }
        if (len < 0) continue; // ICMP port unreachable while the daemon restarts, or a signal
        fovea_dgram_header h;
        const void* payload;
        size_t body;
        if (size_t(len) >= sizeof h) { // kinds of a later minor are skipped, not errors
            std::memcpy(&h, buf, sizeof h);
            if (h.magic == FOVEA_DGRAM_MAGIC && h.version == FOVEA_PROTOCOL_VERSION && h.minor > FOVEA_PROTOCOL_MINOR &&
                h.kind > FOVEA_DGRAM_SUBSCRIBE_COOKIE)
                continue;
        }
        int r = fovea_decode_datagram(buf, size_t(len), &h, &payload, &body);
        if (r != FOVEA_OK) return r; // the message names what was wrong; the next call goes on
        if (h.kind == FOVEA_DGRAM_CHALLENGE) { // the cookie's epochs ran out: renew with the new one
            if (keep_cookie(u, payload)) send_subscribe(u);
            continue;
        }
        if (stale_names(u, h, r)) {
            if (r != FOVEA_OK) return r; // the message says why; the next call goes on
            continue;
        }
        if (h.kind == FOVEA_DGRAM_ACK) {
            fovea_ack_body b;
            std::memcpy(&b, payload, sizeof b);
            grant(u, b.lease_ms);
            continue;
        }
        if (h.kind != FOVEA_DGRAM_DATA) continue;
        // Not one we ask for now (the daemon's datagrams of an earlier subscription).
        if (h.stream_id >= u->wanted.size() || !u->wanted[h.stream_id]) continue;
        const uint32_t type = h.minor == 0 ? fovea_stream_record_type(h.stream_id)
                                           : reinterpret_cast<const fovea_dgram_ext*>(buf + sizeof h)->record_type;
        const uint32_t known = fovea_record_size(type);
        if (!known) continue; // a record type this library does not know: skipped
        const size_t need = size_t(h.count) * known;
        if (need > cap) return fail(FOVEA_ERR_ARGUMENT, "buffer {} < {} bytes of records", cap, need);
        if (h.generation != u->generation) { // daemon restarted: sequences start over
            u->generation = h.generation;
            u->seen.assign(u->seen.size(), false);
        }
        if (u->seen[h.stream_id] && h.dgram_seq > u->expect[h.stream_id] && lost)
            *lost += h.dgram_seq - u->expect[h.stream_id];
        u->seen[h.stream_id] = true;
        u->expect[h.stream_id] = h.dgram_seq + 1;
        if (h.record_size == known) {
            std::memcpy(records, payload, need);
        } else { // longer records of a later minor: their known prefix
            for (size_t i = 0; i < h.count; ++i)
                std::memcpy(static_cast<uint8_t*>(records) + i * known,
                            static_cast<const uint8_t*>(payload) + i * h.record_size, known);
        }
        *stream_id = h.stream_id;
        *n = h.count;
        return FOVEA_OK;
    }
}

} // extern "C"

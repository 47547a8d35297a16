#include "udp_publisher.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "foundation/clock.h"
#include "foundation/thread_name.h"
#include "fovea_ring.h"
#include "graph/stage_graph.h"
#include "log.h"
#include "segment.h"
#include "udp_streams.h"
#include "udp_time.h"

namespace fovea {

namespace {
bool same_addr(const sockaddr_in& a, const sockaddr_in& b) {
    return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

// The client_nonce that opens the time and streams bodies, for an ERROR the
// client can match to its request (0 when the body is too short to hold one).
uint64_t leading_nonce(const uint8_t* body, size_t len) {
    uint64_t nonce = 0;
    if (len >= sizeof nonce) std::memcpy(&nonce, body, sizeof nonce);
    return nonce;
}

// The shortest SUBSCRIBE body of a minor: 1.0 the body alone, 1.1 and later
// with the id list's count.
size_t min_subscribe_body(uint8_t minor) {
    return sizeof(fovea_subscribe_body) + (minor ? sizeof(fovea_subscribe_ext) : 0);
}
} // namespace

int bind_udp_socket(const UdpConfig& cfg) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(cfg.port);
    if (inet_pton(AF_INET, cfg.bind.c_str(), &a.sin_addr) != 1)
        throw std::runtime_error(fmt::format("udp bind address '{}' is not an IPv4 address", cfg.bind));
    const int sock = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (sock < 0) throw std::runtime_error(fmt::format("udp socket: {}", std::strerror(errno)));
    if (bind(sock, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        const int e = errno;
        close(sock);
        throw std::runtime_error(fmt::format("udp bind {}:{}: {}", cfg.bind, cfg.port, std::strerror(e)));
    }
    const int sndbuf = 1 << 20;
    setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof sndbuf);
    return sock;
}

UdpPublisher::UdpPublisher(const UdpConfig& cfg, Segment& seg, StageGraph& graph, int sock)
    : cfg_(cfg), seg_(seg), graph_(graph), sock_(sock), subs_(cfg.max_subscribers), cursor_(seg.stream_count()),
      watchers_(seg.stream_count()) {
    for (auto& sub : subs_) { // every per-stream buffer now: subscribing allocates nothing
        sub.wants.assign(seg.stream_count(), false);
        sub.s.resize(seg.stream_count());
    }
    sockaddr_in a{};
    socklen_t len = sizeof a;
    getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    event_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    stop_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    seg_.watch(event_fd_); // publishing on a stream set_subscriber marks watched wakes the loop
}

UdpPublisher::~UdpPublisher() {
    stop();
    seg_.watch(-1);
    if (sock_ >= 0) close(sock_);
    close(event_fd_);
    close(stop_fd_);
}

void UdpPublisher::start() {
    thread_ = std::thread([this] {
        set_thread_name("udp-publisher");
        loop();
    });
}

void UdpPublisher::stop() {
    if (!thread_.joinable()) return;
    uint64_t one = 1;
    (void)!write(stop_fd_, &one, sizeof one);
    thread_.join();
    // Withdraw this publisher's demand so a restarted one starts from zero.
    const std::vector<bool> none(seg_.stream_count(), false);
    for (auto& s : subs_)
        if (s.used) set_subscriber(&s, none);
}

int UdpPublisher::release_socket() {
    stop();
    return std::exchange(sock_, -1);
}

void UdpPublisher::loop() {
    pollfd fds[3] = {{sock_, POLLIN, 0}, {event_fd_, POLLIN, 0}, {stop_fd_, POLLIN, 0}};
    alignas(8) uint8_t buf[2048];
    for (;;) {
        seg_.watcher_sleeps(); // then a record published from here on signals event_fd_
        const int n = poll(fds, 3, unsent() ? 0 : 50); // 50 ms: lease expiry and partial-batch flush
        seg_.watcher_woke();
        int64_t now = mono_ns();
        if (n > 0 && (fds[2].revents & POLLIN)) return;
        if (n > 0 && (fds[0].revents & POLLIN)) {
            for (int k = 0; k < 64; ++k) { // bounded: a flood cannot starve the data path
                sockaddr_in from{};
                socklen_t fl = sizeof from;
                ssize_t r = recvfrom(sock_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
                if (r < 0) break;
                on_datagram(buf, size_t(r), from);
            }
        }
        if (n > 0 && (fds[1].revents & POLLIN)) {
            uint64_t v;
            (void)!read(event_fd_, &v, sizeof v);
        }
        drain_streams(now);
        expire(now);
    }
}

void UdpPublisher::on_datagram(const uint8_t* p, size_t n, const sockaddr_in& from) {
    fovea_dgram_header h;
    if (n < sizeof h) {
        bad_.fetch_add(1);
        return; // too short to be ours: no reply (no amplification for garbage)
    }
    std::memcpy(&h, p, sizeof h);
    const size_t hsize = fovea_dgram_header_size(&h);
    if (h.magic != FOVEA_DGRAM_MAGIC || h.version != FOVEA_PROTOCOL_VERSION || hsize < sizeof h || hsize > n ||
        (h.minor == 0 && h.header_words != 0)) {
        bad_.fetch_add(1);
        return;
    }
    // Answer in what both speak, never longer than the request.
    const ReplyTo to{from, std::min<uint8_t>(h.minor, FOVEA_PROTOCOL_MINOR), n};
    const uint8_t* body = p + hsize;
    const size_t body_len = n - hsize;
    const bool local = UdpCookies::exempt(from);
    if (h.kind == FOVEA_DGRAM_SUBSCRIBE && local) {
        on_subscribe(h, to, body, body_len);
    } else if (h.kind == FOVEA_DGRAM_SUBSCRIBE) {
        // From another host: prove the address first (§5.1). A body too short
        // to be a subscribe is malformed, not challenged: the challenge is
        // then no bigger than the request, nothing to amplify.
        if (body_len < min_subscribe_body(h.minor)) {
            bad_.fetch_add(1);
            return;
        }
        fovea_subscribe_body b;
        std::memcpy(&b, body, sizeof b);
        challenge(to, b.client_nonce);
    } else if (h.kind == FOVEA_DGRAM_SUBSCRIBE_COOKIE) {
        if (body_len < sizeof(fovea_cookie_body) + min_subscribe_body(h.minor)) {
            bad_.fetch_add(1);
            return;
        }
        const uint8_t* sub = body + sizeof(fovea_cookie_body);
        const size_t sub_len = body_len - sizeof(fovea_cookie_body);
        if (!cookie_ok(body, body_len, from)) { // stale (older than its epochs) or forged: a fresh one
            fovea_subscribe_body b;
            std::memcpy(&b, sub, sizeof b);
            challenge(to, b.client_nonce);
            return;
        }
        on_subscribe(h, to, sub, sub_len);
    } else if (h.kind == FOVEA_DGRAM_UNSUBSCRIBE) {
        if (local || cookie_ok(body, body_len, from)) unsubscribe(from);
        else bad_.fetch_add(1); // a forged unsubscribe kicks nobody
    } else if (h.kind == FOVEA_DGRAM_TIME_REQUEST) { // clock sync: answered at once (udp_time.h)
        const int64_t t1 = mono_ns();
        answered(answer_time_request(sock_, h, body, body_len, from, seg_.header().generation, t1), time_replies_, to,
                 body, body_len);
    } else if (h.kind == FOVEA_DGRAM_STREAMS_REQUEST) { // stream table: no larger than the request (udp_streams.h)
        answered(answer_streams_request(sock_, h, body, body_len, n, from, seg_), streams_replies_, to, body, body_len);
    } else {
        bad_.fetch_add(1);
        reply(to, FOVEA_DGRAM_ERROR, 0, 0, FOVEA_DGRAM_EBADREQUEST);
    }
}

void UdpPublisher::answered(bool ok, std::atomic<uint64_t>& count, const ReplyTo& to, const uint8_t* body,
                            size_t len) {
    if (ok) {
        count.fetch_add(1);
        return;
    }
    bad_.fetch_add(1);
    reply(to, FOVEA_DGRAM_ERROR, leading_nonce(body, len), 0, FOVEA_DGRAM_EBADREQUEST);
}

bool UdpPublisher::cookie_ok(const uint8_t* body, size_t len, const sockaddr_in& from) const {
    fovea_cookie_body c;
    if (len < sizeof c) return false;
    std::memcpy(&c, body, sizeof c);
    return cookies_.check(c.cookie, from, mono_ns());
}

// Every datagram this publisher sends starts so: in the subscriber's minor,
// stamped with the segment's generation.
fovea_dgram_header UdpPublisher::header(uint8_t minor, uint8_t kind) const {
    fovea_dgram_header h = minor ? fovea_dgram_header_make_1_1(kind) : fovea_dgram_header_make(kind);
    h.generation = seg_.header().generation;
    return h;
}

// Callers checked that the request is at least as long (min_subscribe_body).
void UdpPublisher::challenge(const ReplyTo& to, uint64_t nonce) {
    struct {
        fovea_dgram_header h;
        fovea_challenge_body b;
    } m{};
    m.h = header(to.minor, FOVEA_DGRAM_CHALLENGE);
    m.b.client_nonce = nonce;
    m.b.cookie = cookies_.make(to.addr, mono_ns());
    m.b.valid_ms = uint32_t(UdpCookies::kEpochNs / 1'000'000);
    send_reply(to, &m, sizeof m);
    challenges_.fetch_add(1);
}

void UdpPublisher::on_subscribe(const fovea_dgram_header& h, const ReplyTo& to, const uint8_t* body, size_t len) {
    fovea_subscribe_body b;
    // 1.0: exactly the body; 1.1 and later: the body, then the id list.
    if (to.minor == 0 ? len != sizeof b : len < sizeof b) {
        bad_.fetch_add(1);
        reply(to, FOVEA_DGRAM_ERROR, 0, 0, FOVEA_DGRAM_EBADREQUEST);
        return;
    }
    std::memcpy(&b, body, sizeof b);
    Request req = parse_streams(h, b, body + sizeof b, len - sizeof b);
    req.minor = to.minor;
    if (req.status != FOVEA_DGRAM_OK) {
        if (req.status == FOVEA_DGRAM_EBADREQUEST) bad_.fetch_add(1);
        reply(to, FOVEA_DGRAM_ERROR, b.client_nonce, 0, req.status);
        return;
    }
    subscribe(req, b, to);
}

// A 1.0 subscriber names classic streams by mask only (a 1.0 client could not
// decode any other); a 1.1 one adds an id list that reaches every stream.
UdpPublisher::Request UdpPublisher::parse_streams(const fovea_dgram_header& h, const fovea_subscribe_body& b,
                                                  const uint8_t* rest, size_t rest_len) const {
    Request req;
    const uint32_t n = seg_.stream_count();
    req.wants.assign(n, false);
    const uint32_t mask_streams = h.minor == 0 ? uint32_t(FOVEA_STREAM_COUNT) : std::min<uint32_t>(n, 32);
    for (uint32_t i = 0; i < 32; ++i) {
        if (!(b.stream_mask & (1u << i))) continue;
        if (i >= mask_streams) {
            req.status = FOVEA_DGRAM_EBADSTREAM;
            return req;
        }
        req.wants[i] = true;
    }
    if (h.minor > 0) {
        fovea_subscribe_ext ext;
        if (rest_len < sizeof ext) {
            req.status = FOVEA_DGRAM_EBADREQUEST;
            return req;
        }
        std::memcpy(&ext, rest, sizeof ext);
        if (ext.id_count > (rest_len - sizeof ext) / 4) {
            req.status = FOVEA_DGRAM_EBADREQUEST;
            return req;
        }
        for (uint32_t k = 0; k < ext.id_count; ++k) {
            uint32_t id;
            std::memcpy(&id, rest + sizeof ext + 4 * size_t(k), 4);
            if (id >= n) {
                req.status = FOVEA_DGRAM_EBADSTREAM;
                return req;
            }
            req.wants[id] = true;
        }
    }
    bool any = false;
    for (uint32_t i = 0; i < n; ++i) {
        if (!req.wants[i]) continue;
        any = true;
        // A record must fit a datagram with the longest header this daemon writes.
        if (seg_.spec(i).record_size > FOVEA_DGRAM_MAX - FOVEA_DGRAM_HEADER_1_1) req.status = FOVEA_DGRAM_EBADSTREAM;
    }
    if (!any) req.status = FOVEA_DGRAM_EBADSTREAM;
    return req;
}

void UdpPublisher::subscribe(const Request& req, const fovea_subscribe_body& b, const ReplyTo& to) {
    const sockaddr_in& from = to.addr;
    Subscriber *sub = nullptr, *free = nullptr;
    uint32_t from_host = 0; // entries this address holds already (max_per_host)
    for (auto& s : subs_) {
        if (!s.used) {
            if (!free) free = &s;
            continue;
        }
        if (same_addr(s.addr, from)) sub = &s;
        from_host += s.addr.sin_addr.s_addr == from.sin_addr.s_addr;
    }
    if (!sub) {
        sub = free;
        if (!sub || from_host >= cfg_.max_per_host) {
            reply(to, FOVEA_DGRAM_ERROR, b.client_nonce, 0, FOVEA_DGRAM_ETOOMANY);
            return;
        }
        sub->used = true;
        sub->addr = from;
        n_subs_.fetch_add(1);
    }
    if (sub->minor != req.minor) { // the datagram format changes: every stream starts afresh
        set_subscriber(sub, std::vector<bool>(seg_.stream_count(), false)); // frees the entry...
        sub->used = true;                                                      // ...which it keeps
        n_subs_.fetch_add(1);
        sub->minor = req.minor;
    }
    uint32_t lease = std::clamp<uint32_t>(b.lease_ms ? b.lease_ms : 5000, 1000, 60000);
    sub->expires_ns = mono_ns() + int64_t(lease) * 1'000'000;
    sub->max_rate_hz = b.max_rate_hz;
    sub->batch = std::max<uint32_t>(1, b.batch);
    set_subscriber(sub, req.wants);
    reply(to, FOVEA_DGRAM_ACK, b.client_nonce, lease, FOVEA_DGRAM_OK);
}

void UdpPublisher::unsubscribe(const sockaddr_in& from) {
    const std::vector<bool> none(seg_.stream_count(), false);
    for (auto& s : subs_)
        if (s.used && same_addr(s.addr, from)) set_subscriber(&s, none);
}

void UdpPublisher::set_subscriber(Subscriber* sub, const std::vector<bool>& wants) {
    bool any = false;
    for (StreamId i = 0; i < seg_.stream_count(); ++i) {
        const bool had = sub->wants[i], has = wants[i];
        any |= has;
        if (had == has) continue;
        if (has) {
            if (watchers_[i]++ == 0) {
                cursor_[i] = fovea_ring_write_seq(&seg_.stream(i));
                seg_.set_watched(i, true);
            }
            sub->s[i].dgram_seq = 0;
            sub->s[i].last_sent_ns = 0;
            sub->s[i].count = 0;
            graph_.set_demand(i, +1); // demand, as a control-socket subscription is, whatever the id
        } else {
            flush(*sub, i);
            if (--watchers_[i] == 0) seg_.set_watched(i, false);
            graph_.set_demand(i, -1);
        }
        sub->wants[i] = has;
    }
    if (!any) {
        sub->used = false;
        sub->minor = 0;
        n_subs_.fetch_sub(1);
    }
}

void UdpPublisher::reply(const ReplyTo& to, uint8_t kind, uint64_t nonce, uint32_t lease, uint32_t status) {
    struct {
        fovea_dgram_header h;
        fovea_ack_body b;
    } m{};
    m.h = header(to.minor, kind);
    m.b.client_nonce = nonce;
    m.b.lease_ms = lease;
    m.b.status = status;
    send_reply(to, &m, sizeof m);
}

void UdpPublisher::send_reply(const ReplyTo& to, const void* m, size_t len) {
    if (len > to.request_len) return; // a short malformed request: counted bad, never answered
    sendto(sock_, m, len, 0, reinterpret_cast<const sockaddr*>(&to.addr), sizeof to.addr);
}

bool UdpPublisher::unsent() const {
    for (StreamId i = 0; i < seg_.stream_count(); ++i)
        if (watchers_[i] && fovea_ring_write_seq(&seg_.stream(i)) != cursor_[i]) return true;
    return false;
}

void UdpPublisher::drain_streams(int64_t now) {
    alignas(8) uint8_t rec[FOVEA_DGRAM_MAX]; // parse_streams admits only records that fit a datagram
    for (StreamId i = 0; i < seg_.stream_count(); ++i) {
        if (watchers_[i] == 0) continue;
        const fovea_stream_desc& d = seg_.stream(i);
        uint64_t end = fovea_ring_write_seq(&d);
        if (end - cursor_[i] > d.slot_count) { // fell a whole ring behind
            lost_.fetch_add(end - cursor_[i] - d.slot_count);
            cursor_[i] = end - d.slot_count;
        }
        for (bool first = true; cursor_[i] < end; ++cursor_[i]) {
            fovea_ring_status st = fovea_ring_read(seg_.base(), &d, cursor_[i], rec, seg_.spec(i).record_size);
            if (st == FOVEA_RING_NOT_YET) break;
            if (st == FOVEA_RING_OVERWRITTEN) {
                lost_.fetch_add(1);
                continue;
            }
            if (first) wake_lag_ns_.record(now - reinterpret_cast<const fovea_record_header*>(rec)->t_host_ns);
            first = false;
            for (auto& sub : subs_)
                if (sub.used && sub.wants[i]) offer(sub, i, rec, seg_.spec(i).record_size, cursor_[i], now);
        }
        // Partial batches older than 20 ms go out anyway (bounded latency).
        for (auto& sub : subs_)
            if (sub.used && sub.wants[i] && sub.s[i].count &&
                now - sub.s[i].last_sent_ns > 20'000'000)
                flush(sub, i);
    }
}

void UdpPublisher::offer(Subscriber& sub, uint32_t stream, const uint8_t* rec, uint32_t size,
                         uint64_t seq, int64_t now) {
    PerStream& ps = sub.s[stream];
    if (sub.max_rate_hz) { // rate cap: drop records closer than 1/rate to the last one taken
        int64_t min_gap = 1'000'000'000 / sub.max_rate_hz;
        auto* h = reinterpret_cast<const fovea_record_header*>(rec);
        if (ps.last_sent_ns && h->t_host_ns - ps.last_sent_ns < min_gap) return;
        ps.last_sent_ns = h->t_host_ns;
    }
    const size_t hsize = sub.minor ? FOVEA_DGRAM_HEADER_1_1 : sizeof(fovea_dgram_header);
    uint32_t cap = std::min<uint32_t>(sub.batch, uint32_t((FOVEA_DGRAM_MAX - hsize) / size));
    if (ps.count == 0) ps.first_seq = seq;
    std::memcpy(ps.buf + hsize + size_t(ps.count) * size, rec, size);
    ps.newest_t_ns = reinterpret_cast<const fovea_record_header*>(rec)->t_host_ns;
    ++ps.count;
    if (!sub.max_rate_hz) ps.last_sent_ns = now;
    if (ps.count >= cap) flush(sub, stream);
}

void UdpPublisher::flush(Subscriber& sub, uint32_t stream) {
    PerStream& ps = sub.s[stream];
    if (ps.count == 0) return;
    const StreamSpec& sp = seg_.spec(stream);
    fovea_dgram_header h = header(sub.minor, FOVEA_DGRAM_DATA);
    h.stream_id = stream;
    h.record_size = uint16_t(sp.record_size);
    h.count = ps.count;
    h.dgram_seq = ps.dgram_seq++;
    h.first_seq = ps.first_seq;
    std::memcpy(ps.buf, &h, sizeof h);
    if (sub.minor) { // 1.1: the record type, so a receiver can decode any stream id
        fovea_dgram_ext ext{sp.record_type, 0};
        std::memcpy(ps.buf + sizeof h, &ext, sizeof ext);
    }
    size_t len = fovea_dgram_header_size(&h) + size_t(ps.count) * sp.record_size;
    if (sendto(sock_, ps.buf, len, 0, reinterpret_cast<const sockaddr*>(&sub.addr), sizeof sub.addr) < 0)
        dropped_.fetch_add(1); // full socket buffer: the client sees a dgram_seq gap
    else {
        sent_.fetch_add(1);
        send_lag_ns_.record(mono_ns() - ps.newest_t_ns);
    }
    ps.count = 0;
}

void UdpPublisher::expire(int64_t now) {
    for (auto& s : subs_)
        if (s.used && now > s.expires_ns) {
            log_info("udp subscriber {}:{} expired (no renewal)", inet_ntoa(s.addr.sin_addr), ntohs(s.addr.sin_port));
            set_subscriber(&s, std::vector<bool>(seg_.stream_count(), false));
        }
}

nlohmann::json UdpPublisher::describe() const {
    return {{"bind", cfg_.bind},
            {"port", port_},
            {"subscribers", n_subs_.load()},
            {"datagrams_sent", sent_.load()},
            {"datagrams_dropped", dropped_.load()},
            {"bad_datagrams", bad_.load()},
            {"challenges_sent", challenges_.load()},
            {"time_replies", time_replies_.load()},
            {"streams_replies", streams_replies_.load()},
            {"records_lost", lost_.load()},
            {"wake_lag_hist", wake_lag_ns_.json()},
            {"send_lag_hist", send_lag_ns_.json()},
            {"wake_signals", seg_.watch_signals()}};
}

} // namespace fovea

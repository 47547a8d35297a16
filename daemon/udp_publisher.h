// UDP publisher: its own thread owns the socket, the subscriber table and the
// per-subscriber send state, so nothing is shared with the device threads but
// the ring and one eventfd. Subscribers renew a lease; silent ones expire.
#pragma once

#include <netinet/in.h>

#include <array>
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "config.h"
#include "fovea_protocol.h"
#include "histogram.h"
#include "segment.h"
#include "udp_cookie.h"

namespace fovea {

class StageGraph;

// The publisher's socket, bound to cfg's address and port (non-blocking, a
// 1 MiB send buffer). Throws, naming the address, when it cannot be had.
int bind_udp_socket(const UdpConfig& cfg);

class UdpPublisher {
public:
    // Serves on sock (from bind_udp_socket), which it owns from now on.
    UdpPublisher(const UdpConfig& cfg, Segment& seg, StageGraph& graph, int sock);
    ~UdpPublisher();
    void start();
    void stop();
    // Stops and hands its socket over: a reload that keeps the address keeps
    // the port (and the requests queued on it). The publisher then serves nothing.
    int release_socket();
    uint16_t port() const { return port_; }
    const UdpConfig& config() const { return cfg_; }
    nlohmann::json describe() const;

private:
    struct PerStream {
        uint64_t dgram_seq = 0;
        int64_t last_sent_ns = 0;
        uint16_t count = 0;
        uint64_t first_seq = 0;
        int64_t newest_t_ns = 0; // t_host_ns of the last record batched (send_lag_hist)
        alignas(8) uint8_t buf[FOVEA_DGRAM_MAX];
    };
    struct Subscriber {
        bool used = false;
        sockaddr_in addr{};
        uint8_t minor = 0;          // protocol minor of its SUBSCRIBE: datagrams go out in it
        uint32_t max_rate_hz = 0;
        uint32_t batch = 1;
        int64_t expires_ns = 0;
        std::vector<bool> wants;    // by stream id (sized once, at construction)
        std::vector<PerStream> s;   // by stream id (sized once, at construction)
    };
    // Where a reply goes, in which minor, and how long the datagram that
    // prompted it was: no reply is ever longer (protocol.md §5), so a forged
    // source cannot make this daemon amplify toward a victim.
    struct ReplyTo {
        sockaddr_in addr;
        uint8_t minor;
        size_t request_len;
    };
    // A SUBSCRIBE, decoded: which streams, in which minor.
    struct Request {
        std::vector<bool> wants;
        uint8_t minor = 0;
        uint32_t status = FOVEA_DGRAM_OK;
    };

    void loop();
    void on_datagram(const uint8_t* p, size_t n, const sockaddr_in& from);
    // A SUBSCRIBE body (kind 2, or kind 7 after its cookie) from a source
    // entitled to it.
    void on_subscribe(const fovea_dgram_header& h, const ReplyTo& to, const uint8_t* body, size_t len);
    // A stateless request (time, streams) answered (ok: counted in count) or
    // refused as malformed: counted bad, an ERROR with the request's nonce.
    void answered(bool ok, std::atomic<uint64_t>& count, const ReplyTo& to, const uint8_t* body, size_t len);
    // Kind 7's cookie, or a remote UNSUBSCRIBE's: true if from's own.
    bool cookie_ok(const uint8_t* body, size_t len, const sockaddr_in& from) const;
    fovea_dgram_header header(uint8_t minor, uint8_t kind) const;
    void challenge(const ReplyTo& to, uint64_t nonce);
    Request parse_streams(const fovea_dgram_header& h, const fovea_subscribe_body& b, const uint8_t* rest,
                          size_t rest_len) const;
    void subscribe(const Request& req, const fovea_subscribe_body& b, const ReplyTo& to);
    void unsubscribe(const sockaddr_in& from);
    void reply(const ReplyTo& to, uint8_t kind, uint64_t nonce, uint32_t lease, uint32_t status);
    // Sends m unless it is longer than the request; every caller whose reply
    // can be too long has counted that request bad already.
    void send_reply(const ReplyTo& to, const void* m, size_t len);
    bool unsent() const; // a watched stream has a record past its cursor
    void drain_streams(int64_t now);
    void offer(Subscriber& sub, uint32_t stream, const uint8_t* rec, uint32_t size, uint64_t seq, int64_t now);
    void flush(Subscriber& sub, uint32_t stream);
    void expire(int64_t now);
    // Applies a new stream set (empty = remove), keeping demand and watch in step.
    void set_subscriber(Subscriber* sub, const std::vector<bool>& wants);

    UdpConfig cfg_;
    Segment& seg_;
    StageGraph& graph_;
    int sock_ = -1, event_fd_ = -1, stop_fd_ = -1;
    uint16_t port_ = 0;
    std::thread thread_;
    std::vector<Subscriber> subs_;
    std::vector<uint64_t> cursor_;   // next seq to send, by stream id
    std::vector<int> watchers_;      // subscribers, by stream id
    std::atomic<uint64_t> sent_{0}, dropped_{0}, bad_{0}, lost_{0};
    // Where a datagram's latency goes (status, docs/protocol.md §6): a new
    // record's stamp -> this thread draining it (the wake of the publisher),
    // and the newest record's stamp -> its datagram's sendto returned.
    Histogram wake_lag_ns_, send_lag_ns_;
    std::atomic<uint64_t> time_replies_{0}; // clock-sync exchanges answered
    std::atomic<uint64_t> streams_replies_{0}; // stream-table pages answered (§5.3)
    std::atomic<uint32_t> n_subs_{0};
    std::atomic<uint64_t> challenges_{0}; // CHALLENGEs sent (subscribes from other hosts without a good cookie)
    UdpCookies cookies_;
};

} // namespace fovea

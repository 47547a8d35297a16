// No UDP reply is longer than the datagram that prompted it (protocol §5):
// a source address can be forged, so a longer answer would make the daemon
// a reflector that amplifies toward a victim. Every kind, both minors and a
// range of lengths, sent from this machine's LAN address to a real fovead
// bound to every address (loopback is exempt from the cookie, a lab PC is
// not).
#include <gtest/gtest.h>

#include <poll.h>

#include <chrono>
#include <cstring>
#include <vector>

#include "daemon_process.h"
#include "fovea_protocol.h"
#include "lan.h"
#include "scripted.h"

using namespace fovea::test;

namespace {

using Bytes = std::vector<uint8_t>;

// A request of len bytes: a valid header of kind and minor, a zero body.
Bytes request(uint8_t kind, uint8_t minor, size_t len) {
    fovea_dgram_header h = minor ? fovea_dgram_header_make_1_1(kind) : fovea_dgram_header_make(kind);
    h.header_words = minor ? 5 : 0; // a client's header is 40 bytes, whatever the kind
    Bytes b(len, 0);
    std::memcpy(b.data(), &h, std::min(len, sizeof h));
    return b;
}

// A socket on the LAN address, talking to the daemon as another host would.
class LanPeer {
public:
    LanPeer(const std::string& lan, int port) {
        fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        sockaddr_in me{}, daemon{};
        me.sin_family = daemon.sin_family = AF_INET;
        inet_pton(AF_INET, lan.c_str(), &me.sin_addr);
        inet_pton(AF_INET, lan.c_str(), &daemon.sin_addr);
        daemon.sin_port = htons(uint16_t(port));
        ok_ = bind(fd_, reinterpret_cast<sockaddr*>(&me), sizeof me) == 0 &&
              connect(fd_, reinterpret_cast<sockaddr*>(&daemon), sizeof daemon) == 0;
    }
    ~LanPeer() { close(fd_); }
    bool ok() const { return ok_; }

    // Every reply to req. The daemon answers its datagrams in order on one
    // thread, so what arrives before the reply to a barrier (a 64-byte
    // streams request: a 64-byte reply with its nonce) is req's.
    std::vector<Bytes> replies_to(const Bytes& req) {
        const uint64_t nonce = ++barrier_nonce_;
        Bytes barrier = request(FOVEA_DGRAM_STREAMS_REQUEST, 1, sizeof(fovea_dgram_header) + sizeof(fovea_streams_body));
        std::memcpy(barrier.data() + sizeof(fovea_dgram_header), &nonce, sizeof nonce);
        send(fd_, req.data(), req.size(), 0);
        send(fd_, barrier.data(), barrier.size(), 0);
        std::vector<Bytes> out;
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (std::chrono::steady_clock::now() < until) {
            pollfd p{fd_, POLLIN, 0};
            if (poll(&p, 1, 200) <= 0) continue;
            Bytes got(FOVEA_DGRAM_MAX + 64);
            const ssize_t n = recv(fd_, got.data(), got.size(), 0);
            if (n < 0) continue;
            got.resize(size_t(n));
            if (is_barrier_reply(got, nonce)) return out;
            out.push_back(std::move(got));
        }
        ADD_FAILURE() << "no reply to the barrier: the daemon stopped answering";
        return out;
    }

private:
    static bool is_barrier_reply(const Bytes& b, uint64_t nonce) {
        fovea_dgram_header h;
        fovea_streams_body body;
        if (b.size() < sizeof h + sizeof body) return false;
        std::memcpy(&h, b.data(), sizeof h);
        std::memcpy(&body, b.data() + sizeof h, sizeof body);
        return h.kind == FOVEA_DGRAM_STREAMS_REPLY && body.client_nonce == nonce;
    }
    int fd_ = -1;
    bool ok_ = false;
    uint64_t barrier_nonce_ = 1000;
};

uint8_t kind_of(const Bytes& b) {
    fovea_dgram_header h;
    std::memcpy(&h, b.data(), sizeof h);
    return h.kind;
}

struct UdpReplySize : ::testing::Test {
    void SetUp() override {
        if (lan.empty()) GTEST_SKIP() << "no non-loopback IPv4 address on this machine";
        ASSERT_TRUE(peer.ok()) << "cannot bind a UDP socket to " << lan;
    }
    uint64_t udp_count(const char* key) { return d.status()["udp"][key].get<uint64_t>(); }
    std::string lan = lan_address();
    DaemonProcess d{bound_to_all(scripted_config(500))};
    LanPeer peer{lan.empty() ? "127.0.0.1" : lan, d.udp_port()};
};

} // namespace

// Every kind (and one no version knows), in both minors, at every length
// around the header, body and reply sizes: each reply fits in its request.
TEST_F(UdpReplySize, NoReplyIsLongerThanItsRequest) {
    const size_t lengths[] = {40, 47, 48, 55, 56, 63, 64, 71, 72, 79, 80, 96, 200};
    size_t answered = 0;
    for (uint8_t minor : {0, 1})
        for (uint8_t kind : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 99})
            for (size_t len : lengths)
                for (const Bytes& r : peer.replies_to(request(kind, minor, len))) {
                    ++answered;
                    EXPECT_LE(r.size(), len) << "kind " << int(kind) << " minor " << int(minor) << " of " << len
                                             << " bytes got a reply of kind " << int(kind_of(r)) << ", " << r.size()
                                             << " bytes";
                }
    EXPECT_GT(answered, 0u) << "well-formed requests are still answered";
}

// A bare header or a body too short for a subscribe is malformed: counted,
// never challenged, never answered.
TEST_F(UdpReplySize, ShortSubscribesAreCountedBadAndNeverChallenged) {
    const size_t cookie = sizeof(fovea_cookie_body), body = sizeof(fovea_subscribe_body), hdr = sizeof(fovea_dgram_header);
    const struct {
        uint8_t kind, minor;
        size_t len;
    } cases[] = {
        {FOVEA_DGRAM_SUBSCRIBE, 0, hdr},
        {FOVEA_DGRAM_SUBSCRIBE, 1, hdr},
        {FOVEA_DGRAM_SUBSCRIBE, 0, hdr + body - 1},
        {FOVEA_DGRAM_SUBSCRIBE, 1, hdr + body}, // 1.1 needs the id count too
        {FOVEA_DGRAM_SUBSCRIBE_COOKIE, 1, hdr},
        {FOVEA_DGRAM_SUBSCRIBE_COOKIE, 1, hdr + cookie},
        {FOVEA_DGRAM_SUBSCRIBE_COOKIE, 1, hdr + cookie + body},
    };
    for (const auto& c : cases) {
        const uint64_t bad = udp_count("bad_datagrams"), challenges = udp_count("challenges_sent");
        EXPECT_TRUE(peer.replies_to(request(c.kind, c.minor, c.len)).empty())
            << "kind " << int(c.kind) << " minor " << int(c.minor) << ", " << c.len << " bytes";
        EXPECT_EQ(udp_count("bad_datagrams"), bad + 1) << "kind " << int(c.kind) << ", " << c.len << " bytes";
        EXPECT_EQ(udp_count("challenges_sent"), challenges);
    }
}

// An ERROR (56 bytes) is sent only to a request at least that long: shorter
// malformed requests are counted and dropped.
TEST_F(UdpReplySize, AnErrorLongerThanItsRequestIsNotSent) {
    const size_t error_len = sizeof(fovea_dgram_header) + sizeof(fovea_ack_body);
    for (uint8_t kind : {uint8_t(FOVEA_DGRAM_DATA), uint8_t(FOVEA_DGRAM_TIME_REQUEST), uint8_t(FOVEA_DGRAM_STREAMS_REQUEST), uint8_t(99)}) {
        const uint64_t bad = udp_count("bad_datagrams");
        EXPECT_TRUE(peer.replies_to(request(kind, 1, error_len - 1)).empty()) << "kind " << int(kind);
        auto long_enough = peer.replies_to(request(kind, 1, error_len));
        ASSERT_EQ(long_enough.size(), 1u) << "kind " << int(kind);
        EXPECT_EQ(kind_of(long_enough[0]), FOVEA_DGRAM_ERROR);
        EXPECT_EQ(udp_count("bad_datagrams"), bad + 2) << "kind " << int(kind);
    }
}

// The rule does not cost a real client anything: a full subscribe from
// another host is still challenged, with a reply of its own size.
TEST_F(UdpReplySize, AFullSubscribeIsStillChallenged) {
    const size_t full = sizeof(fovea_dgram_header) + sizeof(fovea_subscribe_body);
    auto r = peer.replies_to(request(FOVEA_DGRAM_SUBSCRIBE, 0, full));
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(kind_of(r[0]), FOVEA_DGRAM_CHALLENGE);
    EXPECT_EQ(r[0].size(), full);
}

// The stream table over UDP (protocol §5.3) against a real fovead: the
// listing equals the segment's, a reply is never longer than its request,
// malformed requests are refused and counted, and libfovea's subscriber
// takes stream names and follows a restart that renumbers them.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "daemon_process.h"
#include "loopback_udp.h"
#include "fovea/fovea.hpp"
#include "segment_view.h"

using namespace fovea::test;

namespace {

// Synthetic trackers fixating x = 0.1, 0.2, ... in the order given, the
// others with filtered gaze and events: 8 + 3 (n - 1) streams.
std::string trackers(const std::vector<std::string>& names, int port = 0) {
    std::string cfg = fmt::format("[udp]\nport = {}\n", port);
    for (size_t k = 0; k < names.size(); ++k)
        cfg += fmt::format("\n[[device]]\nname = \"{}\"\ndriver = \"synthetic\"\nmode = \"constant\"\nx = {}\n"
                           "y = 0.5\nrate_hz = 250\n{}",
                           names[k], names[k] == "hmd" ? 0.8 : 0.1 * double(k + 1),
                           k == 0 ? "" : "derived = [\"gaze.filtered\", \"events\"]\n");
    return cfg;
}

// A UDP socket connected to the daemon, for hand-made datagrams.
class RawUdp {
public:
    explicit RawUdp(int port) {
        fd_ = socket(AF_INET, SOCK_DGRAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(uint16_t(port));
        inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
        if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("connect");
    }
    ~RawUdp() { close(fd_); }
    // A streams request of len datagram bytes (header, body, zero padding) from first.
    void request(size_t len, uint32_t first, uint64_t nonce, bool minor1 = true) {
        std::vector<uint8_t> m(len, 0);
        fovea_dgram_header h = minor1 ? fovea_dgram_header_make_1_1(FOVEA_DGRAM_STREAMS_REQUEST)
                                      : fovea_dgram_header_make(FOVEA_DGRAM_STREAMS_REQUEST);
        fovea_streams_body b{};
        b.client_nonce = nonce;
        b.first = first;
        std::memcpy(m.data(), &h, std::min(len, sizeof h));
        if (len > sizeof h) std::memcpy(m.data() + sizeof h, &b, std::min(len - sizeof h, sizeof b));
        if (send(fd_, m.data(), m.size(), 0) != ssize_t(m.size())) throw std::runtime_error("send");
    }
    // The next datagram (empty after 2 s).
    std::vector<uint8_t> next() {
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, 2000) != 1) return {};
        std::vector<uint8_t> buf(2048);
        ssize_t n = recv(fd_, buf.data(), buf.size(), 0);
        buf.resize(n > 0 ? size_t(n) : 0);
        return buf;
    }

private:
    int fd_ = -1;
};

fovea_streams_body body_of(const std::vector<uint8_t>& d) {
    fovea_streams_body b{};
    std::memcpy(&b, d.data() + sizeof(fovea_dgram_header), sizeof b);
    return b;
}

// A UDP port free right now, for a daemon that must keep its port across a restart.
int free_port() { return LoopbackUdp().port; }

fovea_udp_config udp_config(int port) {
    fovea_udp_config cfg{};
    cfg.size = sizeof cfg;
    cfg.port = uint16_t(port);
    cfg.lease_ms = 1000; // renewed every 500 ms: a restarted daemon is found again soon
    return cfg;
}

} // namespace

// 29 streams: two pages of 23. Names, ids, types, sizes and states are the segment's.
TEST(UdpStreams, TheListingEqualsTheSegmentsStreamTable) {
    DaemonProcess d(trackers({"e1", "e2", "e3", "e4", "e5", "e6", "e7", "hmd"}));
    uint64_t generation = 0;
    const auto listed = fovea::udp_streams("127.0.0.1", uint16_t(d.udp_port()), &generation);
    fovea::Client c(d.runtime());
    EXPECT_EQ(generation, c.generation()) << "the generation the ids belong to";
    const auto shm = c.streams();
    ASSERT_EQ(listed.size(), 29u);
    ASSERT_EQ(listed.size(), shm.size());
    for (size_t i = 0; i < shm.size(); ++i) {
        EXPECT_EQ(listed[i].id, shm[i].id);
        EXPECT_STREQ(listed[i].name, shm[i].name);
        EXPECT_EQ(listed[i].record_type, shm[i].record_type) << shm[i].name;
        EXPECT_EQ(listed[i].record_size, shm[i].record_size) << shm[i].name;
        EXPECT_EQ(listed[i].known_size, shm[i].known_size) << shm[i].name;
        EXPECT_EQ(listed[i].slot_count, 0u) << "not carried over UDP";
    }
    EXPECT_STREQ(listed[FOVEA_STREAM_GAZE].name, "gaze");
    EXPECT_EQ(listed[FOVEA_STREAM_GAZE].active, 1u);
    EXPECT_EQ(listed[FOVEA_STREAM_GAZE_3D].active, 0u) << "nobody needs it: not computed";
    EXPECT_EQ(d.status()["udp"]["streams_replies"].get<int>(), 2) << "29 streams in pages of 23";

    // `fovea streams --udp` prints the same table.
    const auto [status, text] = run_stdout(fmt::format("{} streams --json --udp 127.0.0.1:{}", bin("fovea"), d.udp_port()));
    ASSERT_EQ(status, 0) << text;
    const auto rows = nlohmann::json::parse(text)["streams"];
    EXPECT_EQ(nlohmann::json::parse(text)["generation"].get<uint64_t>(), generation);
    ASSERT_EQ(rows.size(), 29u);
    EXPECT_EQ(rows[28]["name"], shm[28].name);
    EXPECT_TRUE(rows[28]["published"].is_null()) << "over UDP there is no count";
}

// The reply holds what fits in the request and never more: no amplification.
TEST(UdpStreams, AReplyIsNeverLongerThanItsRequest) {
    DaemonProcess d(trackers({"e1", "e2", "e3", "e4", "e5", "e6", "e7", "hmd"}));
    RawUdp u(d.udp_port());
    SegmentView v(d.runtime());
    const size_t base = FOVEA_STREAMS_REQUEST_LEN(0); // 64
    struct Case {
        size_t len;
        uint32_t first, count;
    };
    const Case cases[] = {{base, 0, 0},          {base + 47, 0, 0}, {base + 48, 0, 1},  {base + 5 * 48 + 20, 3, 5},
                          {FOVEA_DGRAM_MAX, 0, 23}, {FOVEA_DGRAM_MAX, 23, 6}, {FOVEA_DGRAM_MAX, 29, 0},
                          {FOVEA_DGRAM_MAX, 1000, 0}, {1500, 0, 23}};
    uint64_t nonce = 100;
    for (const Case& c : cases) {
        u.request(c.len, c.first, ++nonce);
        const auto r = u.next();
        ASSERT_FALSE(r.empty()) << "no reply to a " << c.len << "-byte request";
        EXPECT_LE(r.size(), std::min<size_t>(c.len, FOVEA_DGRAM_MAX)) << c.len;
        fovea_dgram_header h;
        const void* body;
        size_t blen;
        ASSERT_EQ(fovea_decode_datagram(r.data(), r.size(), &h, &body, &blen), FOVEA_OK) << fovea_last_error();
        ASSERT_EQ(h.kind, FOVEA_DGRAM_STREAMS_REPLY);
        EXPECT_EQ(h.generation, v.header().generation);
        const auto b = body_of(r);
        EXPECT_EQ(b.client_nonce, nonce);
        EXPECT_EQ(b.total, 29u);
        EXPECT_EQ(b.count, c.count) << c.len << " bytes from " << c.first;
        EXPECT_EQ(b.entry_size, sizeof(fovea_stream_entry));
        for (uint32_t i = 0; i < b.count; ++i) {
            fovea_stream_entry e;
            std::memcpy(&e, r.data() + base + i * sizeof e, sizeof e);
            EXPECT_EQ(e.stream_id, b.first + i);
            EXPECT_STREQ(e.name, v.desc(b.first + i).name);
        }
    }
}

TEST(UdpStreams, MalformedRequestsAreRefusedAndCounted) {
    DaemonProcess d(trackers({"e1", "hmd"}));
    RawUdp u(d.udp_port());
    u.request(FOVEA_DGRAM_MAX, 0, 1, /*minor1=*/false); // a 1.0 header: the kind is 1.1's
    u.request(sizeof(fovea_dgram_header) + sizeof(fovea_streams_body) - 1, 0, 2); // body one byte short
    for (int k = 0; k < 2; ++k) {
        const auto r = u.next();
        ASSERT_FALSE(r.empty());
        fovea_dgram_header h;
        const void* body;
        size_t blen;
        ASSERT_EQ(fovea_decode_datagram(r.data(), r.size(), &h, &body, &blen), FOVEA_OK) << fovea_last_error();
        EXPECT_EQ(h.kind, FOVEA_DGRAM_ERROR);
        fovea_ack_body a;
        std::memcpy(&a, body, sizeof a);
        EXPECT_EQ(a.status, uint32_t(FOVEA_DGRAM_EBADREQUEST));
        EXPECT_EQ(a.client_nonce, uint64_t(k + 1)) << "the client can tell which request was refused";
        EXPECT_LE(r.size(), sizeof(fovea_dgram_header) + sizeof(fovea_ack_body));
    }
    auto udp = d.status()["udp"];
    EXPECT_EQ(udp["bad_datagrams"].get<int>(), 2);
    EXPECT_EQ(udp["streams_replies"].get<int>(), 0);
    EXPECT_EQ(fovea::udp_streams("127.0.0.1", uint16_t(d.udp_port())).size(), 11u) << "and it keeps answering";
}

// A reply that does not hold what it says is refused by the decoder.
TEST(UdpStreams, TheDecoderRefusesRepliesThatLie) {
    struct {
        fovea_dgram_header h;
        fovea_streams_body b;
        fovea_stream_entry e[2];
    } m{};
    m.h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_STREAMS_REPLY);
    m.b = {7, 0, 2, 2, uint16_t(sizeof(fovea_stream_entry)), 0, 0};
    fovea_dgram_header h;
    const void* body;
    size_t blen;
    EXPECT_EQ(fovea_decode_datagram(&m, sizeof m, &h, &body, &blen), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(fovea_decode_datagram(&m, sizeof m - 1, &h, &body, &blen), FOVEA_ERR_PROTOCOL) << "two entries in less";
    EXPECT_NE(std::string(fovea_last_error()).find("does not hold 2 entries"), std::string::npos) << fovea_last_error();
    m.b.entry_size = 40;
    EXPECT_EQ(fovea_decode_datagram(&m, sizeof m, &h, &body, &blen), FOVEA_ERR_PROTOCOL) << "entries shorter than 1.1's";
    m.b.entry_size = sizeof(fovea_stream_entry);
    m.b.first = 1;
    EXPECT_EQ(fovea_decode_datagram(&m, sizeof m, &h, &body, &blen), FOVEA_ERR_PROTOCOL) << "ids 1, 2 of 2 streams";
    m.b.first = 0;
    m.h.minor = 0;
    m.h.header_words = 0;
    EXPECT_EQ(fovea_decode_datagram(&m, sizeof m, &h, &body, &blen), FOVEA_ERR_PROTOCOL) << "a 1.1 kind in 1.0";
}

// By name: "gaze@hmd" is looked up; classic names need no listing (1.0 subscribe).
TEST(UdpStreams, TheSubscriberTakesNames) {
    DaemonProcess d(trackers({"e1", "hmd"}));
    const int port = d.udp_port();
    auto u = fovea::UdpSubscriber::by_name(udp_config(port), {"gaze@hmd", "gaze"});
    SegmentView v(d.runtime());
    const uint32_t hmd = *v.find("gaze@hmd");
    size_t from_hmd = 0, primary = 0;
    for (int i = 0; i < 200 && (from_hmd < 20 || primary < 20); ++i)
        if (auto b = u.recv(std::chrono::milliseconds(100)))
            for (const auto& g : b->as<fovea_gaze_sample>()) {
                ASSERT_TRUE(b->stream == hmd || b->stream == FOVEA_STREAM_GAZE) << b->stream;
                EXPECT_NEAR(g.eye[1].x_norm, b->stream == hmd ? 0.8 : 0.1, 0.02);
                ++(b->stream == hmd ? from_hmd : primary);
            }
    EXPECT_GE(from_hmd, 20u);
    EXPECT_GE(primary, 20u);
    EXPECT_EQ(u.generation(), v.header().generation);
    EXPECT_EQ(d.status()["udp"]["streams_replies"].get<int>(), 1);

    auto classic = fovea::UdpSubscriber::by_name(udp_config(port), {"gaze", "status"});
    EXPECT_TRUE(classic.recv(std::chrono::milliseconds(2000)).has_value());
    EXPECT_EQ(d.status()["udp"]["streams_replies"].get<int>(), 1) << "classic names are the same in every daemon";

    try {
        fovea::UdpSubscriber::by_name(udp_config(port), {"gaze@nope"});
        FAIL() << "an unknown name subscribed";
    } catch (const fovea::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no stream named \"gaze@nope\""), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("gaze@hmd"), std::string::npos) << "names what there is: " << e.what();
    }
}

// A daemon restarted with another tracker before hmd renumbers gaze@hmd: the
// subscriber finds it again and never delivers the stream that took its old id.
TEST(UdpStreams, ANamedSubscriptionFollowsARestartThatRenumbers) {
    const int port = free_port();
    DaemonProcess d(trackers({"e1", "hmd"}, port));
    SegmentView before(d.runtime());
    const uint32_t old_id = *before.find("gaze@hmd");
    auto u = fovea::UdpSubscriber::by_name(udp_config(port), {"gaze@hmd"});
    ASSERT_TRUE(u.recv(std::chrono::milliseconds(2000)).has_value());

    d.stop();
    d.rewrite_config(trackers({"e1", "extra", "hmd"}, port)); // gaze@extra takes hmd's old id
    d.start();
    SegmentView after(d.runtime());
    const uint32_t new_id = *after.find("gaze@hmd");
    ASSERT_NE(new_id, old_id);
    ASSERT_EQ(*after.find("gaze@extra"), old_id);
    size_t renumbered = 0;
    for (int i = 0; i < 100 && renumbered < 20; ++i) {
        auto b = u.recv(std::chrono::milliseconds(100));
        if (!b) continue;
        for (const auto& g : b->as<fovea_gaze_sample>()) {
            EXPECT_NEAR(g.eye[1].x_norm, 0.8, 0.02) << "stream " << b->stream << ": only hmd's gaze";
            if (b->stream == new_id) ++renumbered;
        }
    }
    EXPECT_GE(renumbered, 20u) << "hmd's gaze under its new id";
    EXPECT_EQ(u.generation(), after.header().generation);
    EXPECT_NE(after.header().generation, before.header().generation);
}

// A caller built with the first, shorter fovea_udp_config (no names) is served as before.
TEST(UdpStreams, AFirstVersionConfigStillSubscribes) {
    DaemonProcess d(trackers({"e1"}));
    const uint32_t ids[] = {FOVEA_STREAM_GAZE};
    fovea_udp_config cfg = udp_config(d.udp_port());
    cfg.size = FOVEA_UDP_CONFIG_MIN_SIZE;
    cfg.stream_ids = ids;
    cfg.stream_id_count = 1;
    cfg.stream_names = reinterpret_cast<const char* const*>(uintptr_t(1)); // past its size: never read
    cfg.stream_name_count = 12345;
    fovea_udp* u = nullptr;
    ASSERT_EQ(fovea_udp_open_config(&u, &cfg), FOVEA_OK) << fovea_last_error();
    fovea_gaze_sample buf[8];
    uint32_t sid = 99;
    size_t n = 0;
    EXPECT_EQ(fovea_udp_recv(u, buf, sizeof buf, &sid, &n, nullptr, 2000), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(sid, uint32_t(FOVEA_STREAM_GAZE));
    fovea_udp_close(u);
    cfg.size = FOVEA_UDP_CONFIG_MIN_SIZE - 1;
    EXPECT_EQ(fovea_udp_open_config(&u, &cfg), FOVEA_ERR_ARGUMENT);
}

// A daemon that predates §5.3 answers kind 10 as any unknown kind: ERROR,
// status 3, nonce 0. The listing reports the refusal at once, not a timeout.
TEST(UdpStreams, ADaemonWithoutTheListingRefusesAtOnce) {
    LoopbackUdp old;
    std::thread old_daemon([peer = old.fd] {
        pollfd p{peer, POLLIN, 0};
        if (poll(&p, 1, 5000) != 1) return;
        uint8_t buf[2048];
        sockaddr_in from{};
        socklen_t fl = sizeof from;
        if (recvfrom(peer, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl) < 0) return;
        struct {
            fovea_dgram_header h;
            fovea_ack_body b;
        } m{fovea_dgram_header_make_1_1(FOVEA_DGRAM_ERROR), {0, 0, FOVEA_DGRAM_EBADREQUEST}};
        m.h.generation = 42;
        sendto(peer, &m, sizeof m, 0, reinterpret_cast<sockaddr*>(&from), sizeof from);
    });
    fovea_udp_query q{};
    q.size = sizeof q;
    q.port = uint16_t(old.port);
    q.timeout_ms = 3000; // a timeout would take 9 s
    size_t total = 0;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(fovea_udp_streams(&q, nullptr, 0, 0, &total), FOVEA_ERR_DAEMON);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3)) << "taken for its answer";
    EXPECT_NE(std::string(fovea_last_error()).find("refused the streams request (status 3)"), std::string::npos)
        << fovea_last_error();
    old_daemon.join();
}

// `fovea tail --udp` subscribes by name from wherever the daemon is reachable
// and labels each record with the name it asked for.
TEST(UdpStreams, FoveaTailSubscribesByNameOverUdp) {
    DaemonProcess d(trackers({"e1", "hmd"}));
    const auto [status, text] = run_stdout(
        fmt::format("{} tail gaze@hmd,gaze --udp 127.0.0.1:{} --json --count 40 --seconds 10", bin("fovea"), d.udp_port()));
    ASSERT_EQ(status, 0) << text;
    std::istringstream lines(text);
    int from_hmd = 0, primary = 0;
    for (std::string line; std::getline(lines, line);) {
        const auto j = nlohmann::json::parse(line);
        const std::string stream = j["stream"];
        ASSERT_TRUE(stream == "gaze@hmd" || stream == "gaze") << line;
        EXPECT_NEAR(j["right"]["x_norm"].get<double>(), stream == "gaze@hmd" ? 0.8 : 0.1, 0.02) << line;
        ++(stream == "gaze@hmd" ? from_hmd : primary);
    }
    EXPECT_EQ(from_hmd + primary, 40);
    EXPECT_GT(from_hmd, 0);
    EXPECT_GT(primary, 0);
}

// A zero timeout takes what is queued without blocking, and says so when nothing is.
TEST(UdpStreams, AZeroTimeoutReceiveTakesWhatIsQueued) {
    DaemonProcess d(trackers({"e1"}));
    auto u = fovea::UdpSubscriber::by_name(udp_config(d.udp_port()), {"gaze"});
    std::this_thread::sleep_for(std::chrono::milliseconds(100)); // 250 Hz: about 25 datagrams queue up
    int got = 0;
    while (u.recv(std::chrono::milliseconds(0))) ++got;
    EXPECT_GE(got, 5) << "queued datagrams were not taken";
}

// A port where something is bound but nothing answers: the subscriber's
// handshake and the listing each give up after their three tries and say
// where nobody answered.
TEST(UdpStreams, NobodyAnsweringIsNoDaemonNamingTheAddress) {
    LoopbackUdp mute;
    const int port = mute.port;
    const std::string where = fmt::format("127.0.0.1:{}", port);

    const uint32_t ids[] = {FOVEA_STREAM_GAZE};
    fovea_udp_config cfg = udp_config(port);
    cfg.stream_ids = ids;
    cfg.stream_id_count = 1;
    fovea_udp* u = nullptr;
    EXPECT_EQ(fovea_udp_open_config(&u, &cfg), FOVEA_ERR_NO_DAEMON);
    EXPECT_EQ(u, nullptr);
    EXPECT_EQ(std::string(fovea_last_error()), "no answer from a Fovea daemon at " + where);

    fovea_udp_query q{};
    q.size = sizeof q;
    q.port = uint16_t(port);
    q.timeout_ms = 50;
    size_t total = 0;
    EXPECT_EQ(fovea_udp_streams(&q, nullptr, 0, 0, &total), FOVEA_ERR_NO_DAEMON);
    EXPECT_EQ(std::string(fovea_last_error()), "no answer from a Fovea daemon at " + where + " to a streams request");
}

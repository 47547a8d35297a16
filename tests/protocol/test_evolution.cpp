// The evolution rules of docs/protocol.md §8, against libfovea: a segment and
// datagrams of protocol "1.7" (tests/protocol/future_producer.h: a longer
// header, longer descriptors, longer records, a stream of an unknown type, a
// datagram kind 1.1 does not know) are read by what 1.1 knows.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <thread>

#include "fovea/fovea.h"
#include "future_producer.h"

namespace fs = std::filesystem;
namespace fu = fovea::future;

namespace {

struct FutureSegment {
    std::string dir;
    FutureSegment() {
        dir = (fs::temp_directory_path() / ("fovea-future-" + std::to_string(getpid()))).string();
        fs::create_directories(dir);
        fu::write_segment(dir);
    }
    ~FutureSegment() {
        fu::unlink_segment(dir);
        fs::remove_all(dir);
    }
};

fovea_stream_info info(fovea_client* c, uint32_t id) {
    fovea_stream_info s{};
    s.size = sizeof s;
    EXPECT_EQ(fovea_stream_info_get(c, id, &s), FOVEA_OK) << fovea_last_error();
    return s;
}

} // namespace

TEST(Evolution, A17SegmentListsEveryStreamAndItsTypes) {
    FutureSegment seg;
    fovea_client* c = nullptr;
    ASSERT_EQ(fovea_open(&c, seg.dir.c_str()), FOVEA_OK) << fovea_last_error();
    ASSERT_EQ(fovea_stream_count(c), fu::kStreams);
    for (uint32_t id = 0; id < fu::kStreams; ++id) {
        fovea_stream_info s = info(c, id);
        EXPECT_EQ(s.id, id);
        EXPECT_STREQ(s.name, fu::name_of(id));
        EXPECT_EQ(s.record_type, fu::type_of(id));
        EXPECT_EQ(s.record_size, fu::size_of(id));
        EXPECT_EQ(s.published, fu::kPublished);
        EXPECT_EQ(s.active, 1u);
        uint32_t found = 99;
        ASSERT_EQ(fovea_stream_find(c, fu::name_of(id), &found), FOVEA_OK);
        EXPECT_EQ(found, id);
    }
    EXPECT_EQ(info(c, FOVEA_STREAM_GAZE).known_size, sizeof(fovea_gaze_sample)); // 160 in the segment
    EXPECT_EQ(info(c, fu::kSeat).known_size, fu::kUnknownSize);                 // unknown: all of it
    uint32_t id;
    EXPECT_EQ(fovea_stream_find(c, "gaze@nowhere", &id), FOVEA_ERR_ARGUMENT);
    EXPECT_NE(std::string(fovea_last_error()).find("gaze@hmd"), std::string::npos) << "lists the known names";
    fovea_stream_info small{};
    small.size = 8;
    EXPECT_EQ(fovea_stream_info_get(c, 0, &small), FOVEA_ERR_ARGUMENT);
    fovea_close(c);
}

TEST(Evolution, LongerRecordsArriveAsTheirKnownPrefix) {
    FutureSegment seg;
    fovea_client* c = nullptr;
    ASSERT_EQ(fovea_open(&c, seg.dir.c_str()), FOVEA_OK) << fovea_last_error();
    for (uint32_t id : {uint32_t(FOVEA_STREAM_GAZE), fu::kHmd}) {
        SCOPED_TRACE(fu::name_of(id));
        fovea_reader* r = nullptr;
        ASSERT_EQ(fovea_reader_open(c, id, &r), FOVEA_OK) << fovea_last_error();
        EXPECT_EQ(fovea_reader_record_size(r), sizeof(fovea_gaze_sample));
        uint8_t buf[2 * fu::kLongGaze];
        std::memset(buf, 0x11, sizeof buf);
        ASSERT_EQ(fovea_latest(r, buf, sizeof buf), FOVEA_OK) << fovea_last_error();
        fovea_gaze_sample g;
        std::memcpy(&g, buf, sizeof g);
        EXPECT_EQ(g.h.seq, fu::kPublished - 1);
        EXPECT_EQ(g.h.size, fu::kLongGaze); // the record says how long it really is
        EXPECT_EQ(g.eye[0].x_norm, fu::gaze_x(id, fu::kPublished - 1));
        EXPECT_EQ(g.source_seq, fu::kPublished - 1 + 100);
        for (size_t k = sizeof g; k < sizeof buf; ++k) ASSERT_EQ(buf[k], 0x11) << "copied past the known prefix at " << k;
        // Two more records: read_new packs them at the known size, oldest first.
        fu::publish(seg.dir, id, fu::kPublished);
        fu::publish(seg.dir, id, fu::kPublished + 1);
        fovea_gaze_sample two[4];
        size_t n = 0;
        uint64_t lost = 0;
        ASSERT_EQ(fovea_read_new(r, two, sizeof two, &n, &lost), FOVEA_OK) << fovea_last_error();
        ASSERT_EQ(n, 2u);
        EXPECT_EQ(lost, 0u);
        for (size_t k = 0; k < 2; ++k) {
            EXPECT_EQ(two[k].h.seq, fu::kPublished + k);
            EXPECT_EQ(two[k].eye[0].x_norm, fu::gaze_x(id, fu::kPublished + k));
        }
        fovea_reader_close(r);
    }
    fovea_close(c);
}

TEST(Evolution, AStreamOfAnUnknownTypeIsReadAsBytesNotRefused) {
    FutureSegment seg;
    fovea_client* c = nullptr;
    ASSERT_EQ(fovea_open(&c, seg.dir.c_str()), FOVEA_OK) << fovea_last_error();
    fovea_reader* r = nullptr;
    ASSERT_EQ(fovea_reader_open(c, fu::kSeat, &r), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(fovea_reader_record_size(r), fu::kUnknownSize);
    uint8_t buf[fu::kUnknownSize];
    ASSERT_EQ(fovea_latest(r, buf, sizeof buf), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(std::memcmp(buf, fu::record(fu::kSeat, fu::kPublished - 1).data(), sizeof buf), 0);
    fovea_reader_close(r);
    fovea_close(c);
}

TEST(Evolution, A17DatagramIsDecodedAtItsOwnHeaderSize) {
    auto d = fu::data_dgram(fu::kHmd, 3, 40, 2);
    fovea_dgram_header h;
    const void* body;
    size_t n;
    ASSERT_EQ(fovea_decode_datagram(d.data(), d.size(), &h, &body, &n), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(h.minor, fu::kMinor);
    EXPECT_EQ(static_cast<const uint8_t*>(body) - d.data(), 64);
    EXPECT_EQ(n, 2u * fu::kLongGaze);
    auto unknown = fu::data_dgram(fu::kSeat, 0, 0, 1);
    EXPECT_EQ(fovea_decode_datagram(unknown.data(), unknown.size(), &h, &body, &n), FOVEA_OK) << fovea_last_error();
    auto ack = fu::ack_dgram(42, 1000);
    ASSERT_EQ(fovea_decode_datagram(ack.data(), ack.size(), &h, &body, &n), FOVEA_OK) << fovea_last_error();
    fovea_ack_body a;
    std::memcpy(&a, body, sizeof a);
    EXPECT_EQ(a.client_nonce, 42u);
    auto kind = fu::unknown_kind_dgram();
    EXPECT_EQ(fovea_decode_datagram(kind.data(), kind.size(), &h, &body, &n), FOVEA_ERR_PROTOCOL);
    // Still refused: a record shorter than its type, a header past the end.
    auto bad = d;
    bad[offsetof(fovea_dgram_header, record_size)] = 64; // 64-byte "gaze" records
    EXPECT_EQ(fovea_decode_datagram(bad.data(), bad.size(), &h, &body, &n), FOVEA_ERR_PROTOCOL);
    bad = d;
    bad[offsetof(fovea_dgram_header, header_words)] = 200;
    EXPECT_EQ(fovea_decode_datagram(bad.data(), bad.size(), &h, &body, &n), FOVEA_ERR_PROTOCOL);
}

// A 1.7 daemon on a real UDP socket: it acknowledges a 1.1 subscription, then
// sends a kind 1.1 does not know, data of an unknown type, and data of
// "gaze@hmd" with longer records. The receiver skips the first two.
TEST(Evolution, UdpReceiverSkipsWhatItDoesNotKnowAndCopiesKnownPrefixes) {
    int peer = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(bind(peer, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    getsockname(peer, reinterpret_cast<sockaddr*>(&a), &len);
    std::vector<uint8_t> subscribe;
    std::thread daemon([&] {
        uint8_t buf[2048];
        sockaddr_in from{};
        socklen_t fl = sizeof from;
        pollfd p{peer, POLLIN, 0};
        if (poll(&p, 1, 5000) <= 0) return;
        ssize_t n = recvfrom(peer, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &fl);
        if (n <= 0) return;
        subscribe.assign(buf, buf + n);
        fovea_subscribe_body b;
        std::memcpy(&b, buf + sizeof(fovea_dgram_header), sizeof b);
        for (const auto& d : {fu::ack_dgram(b.client_nonce, 1000), fu::unknown_kind_dgram(),
                              fu::data_dgram(fu::kSeat, 0, 0, 1), fu::data_dgram(fu::kHmd, 0, 10, 3)})
            sendto(peer, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&from), fl);
    });
    const uint32_t ids[] = {fu::kHmd, fu::kSeat};
    fovea_udp_config cfg{};
    cfg.size = sizeof cfg;
    cfg.port = ntohs(a.sin_port);
    cfg.stream_ids = ids;
    cfg.stream_id_count = 2;
    fovea_udp* u = nullptr;
    ASSERT_EQ(fovea_udp_open_config(&u, &cfg), FOVEA_OK) << fovea_last_error();
    fovea_gaze_sample recs[8];
    uint32_t stream = 0;
    size_t n = 0;
    uint64_t lost = 0;
    ASSERT_EQ(fovea_udp_recv(u, recs, sizeof recs, &stream, &n, &lost, 5000), FOVEA_OK) << fovea_last_error();
    daemon.join();
    EXPECT_EQ(stream, fu::kHmd);
    ASSERT_EQ(n, 3u);
    for (size_t k = 0; k < n; ++k) {
        EXPECT_EQ(recs[k].h.seq, 10 + k);
        EXPECT_EQ(recs[k].eye[0].x_norm, fu::gaze_x(fu::kHmd, 10 + k));
    }
    // The subscription was 1.1, naming both ids.
    fovea_dgram_header sh;
    const void* body;
    size_t body_len;
    ASSERT_EQ(fovea_decode_datagram(subscribe.data(), subscribe.size(), &sh, &body, &body_len), FOVEA_OK);
    EXPECT_EQ(sh.minor, 1);
    fovea_subscribe_ext ext;
    std::memcpy(&ext, static_cast<const uint8_t*>(body) + sizeof(fovea_subscribe_body), sizeof ext);
    ASSERT_EQ(ext.id_count, 2u);
    uint32_t got[2];
    std::memcpy(got, static_cast<const uint8_t*>(body) + sizeof(fovea_subscribe_body) + sizeof ext, sizeof got);
    EXPECT_EQ(got[0], fu::kHmd);
    EXPECT_EQ(got[1], fu::kSeat);
    fovea_udp_close(u);
    close(peer);
}

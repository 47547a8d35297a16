// Demand-driven computation: with no subscriber the filter stage does no
// work; it starts within one sample of a subscription (shm or UDP) and stops
// when the last subscriber leaves.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <thread>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "scripted.h"

using namespace fovea::test;

namespace {
uint64_t filter_processed(DaemonProcess& d) {
    auto st = d.status(); // a named copy: ranging over a temporary's member dangles
    for (auto& s : st["stages"])
        if (s["name"] == "filter") return s["processed"].get<uint64_t>();
    return UINT64_MAX;
}
bool filter_active(DaemonProcess& d) {
    auto st = d.status();
    for (auto& s : st["stages"])
        if (s["name"] == "filter") return s["active"].get<bool>();
    return false;
}
} // namespace

TEST(Demand, FilterIdleWithoutSubscribersAndStartsWithinOneSample) {
    DaemonProcess d(scripted_config(1000));
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    EXPECT_EQ(filter_processed(d), 0u);
    EXPECT_FALSE(filter_active(d));

    fovea::Client c(d.runtime());
    auto filtered = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE_FILTERED);
    fovea_shm_header before = c.header();
    EXPECT_EQ(before.streams[FOVEA_STREAM_GAZE_FILTERED].write_seq, 0u);
    const uint64_t raw_asked = before.streams[FOVEA_STREAM_GAZE].write_seq;
    c.subscribe(FOVEA_STREAM_GAZE_FILTERED); // returns after the daemon switched the stage on
    uint64_t raw_next = c.header().streams[FOVEA_STREAM_GAZE].write_seq;
    ASSERT_TRUE(filtered.wait(std::chrono::milliseconds(1000)));
    fovea_gaze_sample buf[16];
    auto got = filtered.read_new(buf);
    ASSERT_FALSE(got.empty());
    // The first filtered record comes from at most one raw sample after the
    // ack, and from none published before the request. (Not "at most one
    // before the ack was read": the daemon switches the stage on before it
    // answers, and a client slow to read write_seq after the answer, as under
    // ASan, sees more raw samples than one since the switch.)
    EXPECT_LE(got[0].source_seq, raw_next + 1);
    EXPECT_GE(got[0].source_seq, raw_asked);
    EXPECT_TRUE(filter_active(d));
    EXPECT_EQ(d.status()["streams"][FOVEA_STREAM_GAZE_FILTERED]["demand"], 1);

    c.unsubscribe(FOVEA_STREAM_GAZE_FILTERED);
    EXPECT_FALSE(filter_active(d));
    uint64_t n1 = filter_processed(d);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_LE(filter_processed(d), n1 + 1) << "the stage kept working without subscribers";
}

TEST(Demand, ClosingTheClientWithdrawsItsNeed) {
    DaemonProcess d(scripted_config(500));
    {
        fovea::Client c(d.runtime());
        c.subscribe(FOVEA_STREAM_GAZE_FILTERED);
        EXPECT_TRUE(filter_active(d));
    }
    EXPECT_TRUE(eventually([&] { return !filter_active(d); }));
}

TEST(Demand, UdpSubscriptionDrivesTheStageAndExpires) {
    DaemonProcess d(scripted_config(500));
    fovea_udp_options o{};
    o.port = uint16_t(d.udp_port());
    o.stream_mask = 1u << FOVEA_STREAM_GAZE_FILTERED;
    o.lease_ms = 1000;
    {
        fovea::UdpSubscriber u(o);
        EXPECT_TRUE(filter_active(d));
        auto b = u.recv(std::chrono::milliseconds(1000));
        ASSERT_TRUE(b.has_value());
        EXPECT_EQ(b->stream, uint32_t(FOVEA_STREAM_GAZE_FILTERED));
    }
    EXPECT_TRUE(eventually([&] { return !filter_active(d); })) << "unsubscribe on close";

    // A subscriber that goes silent (never renews) is forgotten after its lease.
    int s = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(d.udp_port()));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    struct {
        fovea_dgram_header h;
        fovea_subscribe_body b;
    } m{};
    m.h.magic = FOVEA_DGRAM_MAGIC;
    m.h.version = FOVEA_PROTOCOL_VERSION;
    m.h.kind = FOVEA_DGRAM_SUBSCRIBE;
    m.b.stream_mask = 1u << FOVEA_STREAM_GAZE_FILTERED;
    m.b.lease_ms = 1000;
    sendto(s, &m, sizeof m, 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
    EXPECT_TRUE(eventually([&] { return filter_active(d); }, std::chrono::milliseconds(500)));
    EXPECT_TRUE(eventually([&] { return !filter_active(d); }, std::chrono::milliseconds(2500)))
        << "silent subscriber not forgotten";
    EXPECT_EQ(d.status()["udp"]["subscribers"], 0);
    close(s);
}

// libfovea's UDP subscriber against a real fovead bound to every address,
// from this machine's non-loopback address (issue 11, protocol §5.1): it
// answers the CHALLENGE with the cookie and gets data; the daemon keeps no
// entry for an address that never answered.
#include <gtest/gtest.h>

#include <string>

#include "daemon_process.h"
#include "fovea/fovea.h"
#include "lan.h"
#include "scripted.h"

using namespace fovea::test;

namespace {

fovea_udp_config from_lan(const std::string& lan, int port) {
    fovea_udp_config c{};
    c.size = sizeof c;
    c.host = lan.c_str();
    c.port = uint16_t(port);
    return c;
}

} // namespace

TEST(UdpCookie, SubscriberOffTheHostAnswersTheChallengeAndGetsData) {
    const std::string lan = lan_address();
    if (lan.empty()) GTEST_SKIP() << "no non-loopback IPv4 address on this machine";
    DaemonProcess d(bound_to_all(scripted_config(500)));
    const uint32_t ids[] = {FOVEA_STREAM_GAZE};
    fovea_udp_config c = from_lan(lan, d.udp_port());
    c.stream_ids = ids;
    c.stream_id_count = 1;
    fovea_udp* u = nullptr;
    ASSERT_EQ(fovea_udp_open_config(&u, &c), FOVEA_OK) << fovea_last_error();
    fovea_gaze_sample buf[8];
    uint32_t sid = 99;
    size_t n = 0;
    ASSERT_EQ(fovea_udp_recv(u, buf, sizeof buf, &sid, &n, nullptr, 2000), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(sid, uint32_t(FOVEA_STREAM_GAZE));
    EXPECT_GE(n, 1u);
    auto udp = d.status()["udp"];
    EXPECT_EQ(udp["subscribers"].get<int>(), 1);
    EXPECT_GE(udp["challenges_sent"].get<int>(), 1);
    fovea_udp_close(u); // its unsubscribe carries the cookie: honoured
    bool gone = eventually([&] { return d.status()["udp"]["subscribers"].get<int>() == 0; }, std::chrono::seconds(2));
    EXPECT_TRUE(gone);
}

// From another host the stream table needs no cookie (its reply is never
// longer than the request), and a subscription by name then proves the
// address as any other: "gaze@hmd" arrives.
TEST(UdpCookie, OffTheHostStreamsAreListedAndSubscribedByName) {
    const std::string lan = lan_address();
    if (lan.empty()) GTEST_SKIP() << "no non-loopback IPv4 address on this machine";
    DaemonProcess d(bound_to_all(scripted_config(
        500, "\n[[device]]\nname = \"hmd\"\ndriver = \"synthetic\"\nmode = \"constant\"\nx = 0.8\ny = 0.5\nrate_hz = 250\n")));
    fovea_udp_query q{};
    q.size = sizeof q;
    q.host = lan.c_str();
    q.port = uint16_t(d.udp_port());
    fovea_stream_info infos[16];
    size_t total = 0;
    ASSERT_EQ(fovea_udp_streams(&q, infos, sizeof infos[0], 16, &total), FOVEA_OK) << fovea_last_error();
    ASSERT_EQ(total, 9u);
    EXPECT_STREQ(infos[8].name, "gaze@hmd");
    EXPECT_EQ(d.status()["udp"]["challenges_sent"].get<int>(), 0) << "listing needs no proof of address";

    const char* names[] = {"gaze@hmd"};
    fovea_udp_config c = from_lan(lan, q.port);
    c.stream_names = names;
    c.stream_name_count = 1;
    fovea_udp* u = nullptr;
    ASSERT_EQ(fovea_udp_open_config(&u, &c), FOVEA_OK) << fovea_last_error();
    fovea_gaze_sample buf[8];
    uint32_t sid = 99;
    size_t n = 0;
    ASSERT_EQ(fovea_udp_recv(u, buf, sizeof buf, &sid, &n, nullptr, 2000), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(sid, infos[8].id);
    ASSERT_GE(n, 1u);
    EXPECT_NEAR(buf[0].eye[1].x_norm, 0.8, 0.02);
    EXPECT_GE(d.status()["udp"]["challenges_sent"].get<int>(), 1);
    fovea_udp_close(u);
}

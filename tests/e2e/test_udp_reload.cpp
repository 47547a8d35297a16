// A reload and the UDP publisher (docs/service.md, "Reload"): a new address
// that cannot be bound refuses the reload before anything stops, so the
// running publisher keeps its subscribers; reloading the same file once the
// port is free applies it; a reload that keeps the address keeps the port.
#include <gtest/gtest.h>

#include <string>

#include <fmt/format.h>

#include "daemon_process.h"
#include "fovea/fovea.h"
#include "loopback_udp.h"

using namespace fovea::test;

namespace {

std::string config(int port, int max_subscribers = 64) {
    return fmt::format("[udp]\nport = {}\nmax_subscribers = {}\n\n[[device]]\ndriver = \"synthetic\"\n"
                       "mode = \"constant\"\nrate_hz = 250\n",
                       port, max_subscribers);
}

bool receives(fovea_udp* u) {
    fovea_gaze_sample buf[8];
    uint32_t sid = 0;
    size_t n = 0;
    return fovea_udp_recv(u, buf, sizeof buf, &sid, &n, nullptr, 2000) == FOVEA_OK && n > 0;
}

} // namespace

TEST(UdpReload, APortThatCannotBeBoundRefusesTheReloadAndTheSubscribersKeepTheirData) {
    DaemonProcess d(config(0));
    const int port = d.udp_port();
    fovea_udp* u = subscribe_one(port, FOVEA_STREAM_GAZE);
    ASSERT_NE(u, nullptr) << fovea_last_error();
    ASSERT_TRUE(receives(u)) << fovea_last_error();

    LoopbackUdp held; // the daemon cannot bind this port
    d.rewrite_config(config(held.port));
    auto r = d.request({{"cmd", "reload"}});
    EXPECT_EQ(r["ok"], false);
    const std::string err = r.value("error", "");
    EXPECT_NE(err.find(fmt::format("udp bind 127.0.0.1:{}", held.port)), std::string::npos) << err;
    EXPECT_NE(err.find("in use"), std::string::npos) << err;
    auto st = d.status();
    EXPECT_EQ(st["udp"]["port"], port) << "the running publisher stays";
    EXPECT_EQ(st["udp"]["subscribers"], 1) << "and keeps its subscriber";
    ASSERT_TRUE(receives(u)) << "data still flows: " << fovea_last_error();
    fovea_udp_close(u);

    // The same file once the port is free: compared with what runs, not with
    // the file read last, so it is applied now.
    held.release();
    r = d.request({{"cmd", "reload"}});
    EXPECT_EQ(r["ok"], true) << r.dump();
    EXPECT_EQ(d.udp_port(), held.port);
    u = subscribe_one(held.port, FOVEA_STREAM_GAZE);
    ASSERT_NE(u, nullptr) << fovea_last_error();
    EXPECT_TRUE(receives(u)) << fovea_last_error();
    fovea_udp_close(u);
}

TEST(UdpReload, AReloadThatKeepsTheAddressKeepsThePort) {
    DaemonProcess d(config(0));
    const int port = d.udp_port(); // ephemeral: a rebind would almost surely get another
    d.rewrite_config(config(0, 8)); // a new publisher (another table size) on the same socket
    auto r = d.request({{"cmd", "reload"}});
    ASSERT_EQ(r["ok"], true) << r.dump();
    EXPECT_EQ(d.udp_port(), port);
    fovea_udp* u = subscribe_one(port, FOVEA_STREAM_GAZE);
    ASSERT_NE(u, nullptr) << fovea_last_error();
    EXPECT_TRUE(receives(u)) << fovea_last_error();
    fovea_udp_close(u);
}

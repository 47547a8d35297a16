// The stream table follows the configuration: a reload that adds a source
// starts a new segment generation holding its streams, and the daemon keeps
// serving; a reload that keeps the stream set keeps the generation.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>

#include <fmt/format.h>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "segment_view.h"

using namespace fovea::test;

namespace {
std::string one(double rate) {
    return fmt::format("[udp]\nenabled = false\n\n[[device]]\nname = \"a\"\ndriver = \"synthetic\"\nrate_hz = {}\n", rate);
}
uint64_t generation(DaemonProcess& d) { return d.status()["daemon"]["generation"].get<uint64_t>(); }

// n synthetic trackers e1..en, each fixating x = k / 25, the others with
// their own filtered gaze and events: 8 + 3 (n - 1) streams (the classic
// seven and gaze.predicted).
std::string trackers(int n) {
    std::string cfg = "[udp]\nport = 0\n";
    for (int k = 1; k <= n; ++k)
        cfg += fmt::format("\n[[device]]\nname = \"e{}\"\ndriver = \"synthetic\"\nmode = \"constant\"\nx = {}\n"
                           "y = 0.5\nrate_hz = 250\n{}",
                           k, k / 25.0, k == 1 ? "" : "derived = [\"gaze.filtered\", \"events\"]\n");
    return cfg;
}
} // namespace

// Past the 16 descriptors a 1.0 header holds inline: eight trackers need 29
// streams, and the last tracker's are read over shared memory and UDP (whose
// subscription is the demand that has its filtered gaze computed).
TEST(StreamTable, EightTrackersGetTheirStreamsPastTheInlineSixteen) {
    DaemonProcess d(trackers(8));
    SegmentView v(d.runtime());
    const auto raw = v.find("gaze@e8"), filtered = v.find("gaze.filtered@e8");
    ASSERT_TRUE(raw && filtered);
    EXPECT_GE(*filtered, FOVEA_MAX_STREAMS);
    EXPECT_EQ(d.status()["streams"].size(), 8u + 3u * 7u);
    ASSERT_TRUE(eventually([&] { return v.write_seq(*raw) > 20; }));
    EXPECT_NEAR(v.latest<fovea_gaze_sample>(*raw)->eye[1].x_norm, 0.32, 0.02);

    fovea_udp_config cfg{};
    cfg.size = sizeof cfg;
    cfg.port = d.status()["udp"]["port"].get<uint16_t>();
    fovea::UdpSubscriber u(cfg, {*filtered}); // asking for it is the demand that computes it
    size_t got = 0;
    for (int i = 0; i < 40 && got < 20; ++i)
        if (auto b = u.recv(std::chrono::milliseconds(100))) {
            ASSERT_EQ(b->stream, *filtered);
            for (const auto& g : b->as<fovea_gaze_sample>()) {
                EXPECT_NEAR(g.eye[1].x_norm, 0.32, 0.02);
                ++got;
            }
        }
    EXPECT_GE(got, 20u) << "the filtered gaze of the eighth tracker over UDP";

    // `fovea streams` lists them all, and names every record type it was built with.
    const auto [status, text] = run_stdout(bin("fovea") + " streams --json --runtime-dir " + d.runtime());
    ASSERT_EQ(status, 0) << text;
    const auto listed = nlohmann::json::parse(text)["streams"];
    ASSERT_EQ(listed.size(), 8u + 3u * 7u);
    for (const auto& st : listed) EXPECT_TRUE(st["record_type_name"].is_string()) << st.dump();
    EXPECT_EQ(listed[*filtered]["name"], "gaze.filtered@e8");
}

TEST(StreamTable, MoreStreamsThanTheWaitFileHoldsIsAConfigError) {
    // 8 + 3 * 19 = 65 streams: a refusal naming the limit and the stream past it.
    TempDir t;
    auto [code, out] = run_fovead({"--config", t.file("many.toml", trackers(20)), "--runtime-dir", t.path + "/run"});
    EXPECT_EQ(code, 2) << out;
    EXPECT_NE(out.find("the devices need more than 64 streams (stream \"events@e20\")"), std::string::npos) << out;
}

TEST(StreamTable, AReloadThatAddsASourceStartsANewGeneration) {
    DaemonProcess d(one(250));
    const uint64_t g0 = generation(d);
    d.rewrite_config(one(250) + "\n[[device]]\nname = \"b\"\ndriver = \"synthetic\"\nmode = \"constant\"\nx = 0.9\n"
                                "y = 0.1\nderived = [\"gaze.filtered\"]\n");
    auto r = d.request({{"cmd", "reload"}});
    ASSERT_EQ(r["ok"], true) << r.dump();
    EXPECT_NE(generation(d), g0) << "a new stream set is a new segment generation";
    SegmentView v(d.runtime());
    auto id = v.find("gaze@b");
    ASSERT_TRUE(id.has_value());
    ASSERT_TRUE(v.find("gaze.filtered@b").has_value());
    ASSERT_TRUE(eventually([&] { return v.write_seq(*id) > 50; }));
    auto last = v.latest<fovea_gaze_sample>(*id);
    ASSERT_TRUE(last);
    EXPECT_NEAR(last->eye[1].x_norm, 0.9, 0.02);
    ASSERT_TRUE(eventually([&] { return v.write_seq(FOVEA_STREAM_GAZE) > 50; })) << "the primary streams on";

    // Same stream set, other parameters: same generation.
    const uint64_t g1 = generation(d);
    d.rewrite_config(one(250) + "\n[[device]]\nname = \"b\"\ndriver = \"synthetic\"\nmode = \"constant\"\nx = 0.2\n"
                                "y = 0.1\nderived = [\"gaze.filtered\"]\n");
    ASSERT_EQ(d.request({{"cmd", "reload"}})["ok"], true);
    EXPECT_EQ(generation(d), g1);
    EXPECT_TRUE(eventually([&] {
        auto s = v.latest<fovea_gaze_sample>(*id);
        return s && std::fabs(s->eye[1].x_norm - 0.2) < 0.02;
    }));
    // A bad table leaves everything as it was.
    d.rewrite_config(one(250) + "\n[[device]]\nname = \"b\"\ndriver = \"synthetic\"\nderived = [\"nope\"]\n");
    r = d.request({{"cmd", "reload"}});
    EXPECT_EQ(r["ok"], false);
    EXPECT_NE(r["error"].get<std::string>().find("derived"), std::string::npos) << r.dump();
    EXPECT_EQ(generation(d), g1);
}

// A device name its KIND@NAME streams cannot carry (capitals) is refused at
// start and at reload with the device and the rule named; a refused reload
// leaves the running daemon and its segment as they were.
TEST(StreamTable, ADeviceNameItsStreamsCannotCarryIsRefusedAtStartAndReload) {
    const std::string hmd = one(250) + "\n[[device]]\nname = \"HMD\"\ndriver = \"synthetic\"\n";
    const std::string why = "device \"HMD\" gets KIND@HMD streams, but stream name \"gaze@HMD\"";
    TempDir t;
    auto [code, out] = run_fovead({"--config", t.file("hmd.toml", hmd), "--runtime-dir", t.path + "/run"});
    EXPECT_EQ(code, 2) << out;
    EXPECT_NE(out.find(why), std::string::npos) << out;

    DaemonProcess d(one(250));
    const uint64_t g0 = generation(d);
    d.rewrite_config(hmd);
    auto r = d.request({{"cmd", "reload"}});
    EXPECT_EQ(r["ok"], false);
    EXPECT_NE(r["error"].get<std::string>().find(why), std::string::npos) << r.dump();
    EXPECT_EQ(generation(d), g0);
    SegmentView v(d.runtime());
    const uint64_t seq = v.write_seq(FOVEA_STREAM_GAZE);
    EXPECT_TRUE(eventually([&] { return v.write_seq(FOVEA_STREAM_GAZE) > seq + 10; })) << "the old device keeps streaming";
}

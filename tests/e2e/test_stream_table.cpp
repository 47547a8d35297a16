// The stream table follows the configuration: a reload that adds a source
// starts a new segment generation holding its streams, and the daemon keeps
// serving; a reload that keeps the stream set keeps the generation.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>

#include <fmt/format.h>

#include "daemon_process.h"
#include "segment_view.h"

using namespace fovea::test;

namespace {
std::string one(double rate) {
    return fmt::format("[udp]\nenabled = false\n\n[[device]]\nname = \"a\"\ndriver = \"synthetic\"\nrate_hz = {}\n", rate);
}
uint64_t generation(DaemonProcess& d) { return d.status()["daemon"]["generation"].get<uint64_t>(); }
} // namespace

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

// HID eye tracker through its transport seam (this machine has no uhid, so
// the emulator stands in for hidraw behind the same HidDevice interface):
// descriptor-located fields, features, Control mode, samples against truth,
// stall / unplug / unknown reports.
#include <gtest/gtest.h>

#include <cmath>

#include "e2e_util.h"
#include "hid/hid.h"
#include "hid_emulator.h"

using namespace fovea;
using namespace fovea::test;

namespace {

std::unique_ptr<Adaptor> adaptor(sim::HidEmulator& e, toml::table& t) {
    t = toml::parse("driver = \"hid\"\ntimeout_ms = 300\n");
    DeviceConfig cfg;
    cfg.name = "hid";
    cfg.driver = "hid";
    cfg.table = &t;
    cfg.source = "<test>";
    return make_hid_with(cfg, [&e] { return e.open(); });
}

} // namespace

TEST(HidE2E, TrackingReportsMatchTruthAndFeaturesAreRead) {
    sim::HidEmuOptions o;
    o.truth_path = unique_path("hid") + ".truth";
    o.observer.blink_rate_hz = 0;
    sim::HidEmulator e(o);
    toml::table t;
    Running r(adaptor(e, t));
    sleep_ms(700);
    r.finish();
    EXPECT_EQ(e.mode(), 0) << "stop turns gaze output off again";
    auto truth = read_jsonl(o.truth_path);
    ASSERT_GT(r.gaze.size(), 40u);
    ASSERT_GE(truth.size(), r.gaze.size());
    const Screen sc;
    for (size_t i = 0; i < r.gaze.size(); ++i) {
        const auto& g = r.gaze[i];
        double x = (truth[i]["left"]["x_px"].get<double>() + truth[i]["right"]["x_px"].get<double>()) / 2;
        double y = (truth[i]["left"]["y_px"].get<double>() + truth[i]["right"]["y_px"].get<double>()) / 2;
        // 1 µm quantisation on the display is ~0.004 px.
        EXPECT_NEAR(g.eye[0].x_px, x, 0.01);
        EXPECT_NEAR(g.eye[1].y_px, y, 0.01);
        EXPECT_TRUE(g.eye[0].valid & FOVEA_EYE_POSITION);
        EXPECT_NEAR(g.eye[0].pos_mm[0], -31.5, 1e-3);
        EXPECT_NEAR(g.eye[1].distance_mm, sc.distance_m * 1000, 1e-3);
        if (i) {
            EXPECT_NEAR(double(g.h.t_device_ns - r.gaze[i - 1].h.t_device_ns), 1e9 / 90, 2e6);
        }
    }
    Capabilities c = r.a->capabilities();
    EXPECT_EQ(c.nominal_rate_hz, 90) << "from the Status feature report";
    EXPECT_TRUE(c.flags & FOVEA_CAP_EYE_POSITION);
    EXPECT_NE(c.model.find("quality 1"), std::string::npos) << c.model;
    unlink(o.truth_path.c_str());
}

TEST(HidE2E, StallUnplugAndUnknownReports) {
    sim::HidEmuOptions o;
    o.faults.stall_at_s = 0.2;
    o.faults.stall_ms = 500;
    o.faults.disconnect_at_s = 1.0;
    o.faults.reconnect_ms = 400;
    o.faults.garbage_every_s = 0.05;
    sim::HidEmulator e(o);
    toml::table t;
    Running r(adaptor(e, t));
    sleep_ms(1900);
    r.finish();
    EXPECT_GE(r.lost_events(), 2u) << "the stall and the unplug";
    ASSERT_FALSE(r.gaze.empty());
    EXPECT_GT(r.gaze.back().h.t_host_ns - r.gaze.front().h.t_host_ns, 1'500'000'000) << "resumed after re-plug";
    for (auto& g : r.gaze) EXPECT_TRUE(g.eye[0].valid & FOVEA_EYE_GAZE) << "unknown report ids are not samples";
}

TEST(HidE2E, NonTrackerDescriptorIsRefused) {
    struct Mouseish final : hid::HidDevice {
        std::vector<uint8_t> report_descriptor() override {
            return {0x05, 0x01, 0x09, 0x02, 0xA1, 0x01, 0x75, 0x08, 0x95, 0x01, 0x09, 0x30, 0x81, 0x02, 0xC0};
        }
        size_t read_input(std::span<uint8_t>, int, int64_t*) override { return 0; }
        size_t get_feature(uint8_t, std::span<uint8_t>) override { return 0; }
        bool set_feature(std::span<const uint8_t>) override { return false; }
        std::string describe() const override { return "a mouse"; }
    };
    toml::table t = toml::parse("driver = \"hid\"\n");
    DeviceConfig cfg;
    cfg.table = &t;
    auto a = make_hid_with(cfg, [] { return std::make_unique<Mouseish>(); });
    try {
        a->open();
        FAIL();
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("not an eye tracker"), std::string::npos) << e.what();
    }
}

TEST(HidE2E, HidrawEnumerationFindsNoTrackerHere) {
    // Real hidapi path: on this machine no usage-page-0x12 device exists, so
    // the adaptor must fail cleanly (and it would pick one up where it does).
    if (!hid::enumerate_trackers().empty()) GTEST_SKIP() << "a real HID eye tracker is attached";
    toml::table t = toml::parse("driver = \"hid\"\n");
    DeviceConfig cfg;
    cfg.table = &t;
    auto a = make_hid(cfg);
    EXPECT_THROW(a->open(), DeviceError);
}

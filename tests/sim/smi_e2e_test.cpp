// SMI end to end: adaptor <-> UDP <-> emulator. Binocular samples against
// truth, device µs timestamps, calibration/validation passthrough, faults,
// and an absent tracker.
#include <gtest/gtest.h>

#include <cmath>

#include "adaptor_util.h"
#include "e2e_util.h"
#include "smi_emulator.h"

using namespace fovea;
using namespace fovea::test;

namespace {

struct Ports {
    uint16_t cmd = sim::free_udp_port(), data = sim::free_udp_port();
};

sim::SmiEmuOptions emu(const Ports& p) {
    sim::SmiEmuOptions o;
    o.command_port = p.cmd;
    o.data_port = p.data;
    o.rate_hz = 250;
    o.observer.blink_rate_hz = 2;
    o.cal_step_ms = 50;
    return o;
}

std::unique_ptr<Adaptor> adaptor(const Ports& p, const std::string& extra = "") {
    return sim::make_adaptor(fmt::format("{{driver=\"smi\", host=\"127.0.0.1\", command_port={}, data_port={}, "
                                         "format=\"%ET %TU %SX %SY %DX %DY %PD\", timeout_ms=300{}}}",
                                         p.cmd, p.data, extra));
}

} // namespace

TEST(SmiE2E, BinocularSamplesMatchTruthWithDeviceTime) {
    Ports p;
    auto o = emu(p);
    o.truth_path = unique_path("smi") + ".truth";
    sim::SmiEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    Running r(adaptor(p, ", rate_hz=120"));
    sleep_ms(1000);
    b.finish(); // the tracker stops first: every datagram it sent is then owed to the adaptor
    auto truth = read_jsonl(o.truth_path);
    r.wait_for_gaze(truth.size(), 5000);
    r.finish();
    ASSERT_GT(r.gaze.size(), 80u);
    EXPECT_LT(r.gaze.size(), 150u) << "ET_STR 120 must lower the output rate";
    EXPECT_GE(r.gaze.size() + 2, truth.size());
    size_t blinks = 0;
    for (size_t i = 0; i < std::min(r.gaze.size(), truth.size()); ++i) {
        const auto& g = r.gaze[i];
        const auto& t = truth[i];
        for (int eye = 0; eye < 2; ++eye) {
            const auto& te = t[eye == 0 ? "left" : "right"];
            if (!te["open"].get<bool>()) {
                EXPECT_EQ(g.eye[eye].valid, FOVEA_EYE_BLINK);
                ++blinks;
                continue;
            }
            EXPECT_NEAR(g.eye[eye].x_px, te["x_px"].get<double>(), 0.501);
            EXPECT_NEAR(g.eye[eye].y_px, te["y_px"].get<double>(), 0.501);
            EXPECT_NEAR(g.eye[eye].pupil_mm, te["pupil_mm"].get<double>(), 0.002);
        }
        if (i) {
            int64_t dt = g.h.t_device_ns - r.gaze[i - 1].h.t_device_ns;
            EXPECT_GT(dt, 5'000'000);
            EXPECT_LT(dt, 15'000'000);
        }
    }
    EXPECT_GT(blinks, 0u);
    unlink(o.truth_path.c_str());
}

TEST(SmiE2E, CalibrationAndValidationPassThroughTheControlChannel) {
    Ports p;
    sim::SmiEmulator e(emu(p));
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    Running r(adaptor(p));
    sleep_ms(200);
    // The SMI declares a text command channel: lines go in as commands,
    // the device's dialogue comes back as device messages.
    ASSERT_TRUE(r.a->capabilities().text_commands);
    auto send = [&](const char* line) {
        DeviceCommand c;
        c.op = DeviceCommand::Text;
        std::snprintf(c.text, sizeof c.text, "%s", line);
        r.sink.push_command(c);
    };
    send("ET_CAL 9");
    std::vector<std::string> msgs;
    auto take = [&] {
        for (auto& x : r.sink.take_messages()) msgs.push_back(x);
    };
    int64_t end = mono_ns() + 2'000'000'000;
    while (mono_ns() < end && (msgs.empty() || msgs.back() != "ET_FIN")) {
        take();
        sleep_ms(10);
    }
    send("ET_VLS");
    sleep_ms(100);
    take();
    r.finish();
    int pnt = 0, chg = 0, vls = 0;
    for (auto& x : msgs) pnt += x.rfind("ET_PNT", 0) == 0, chg += x.rfind("ET_CHG", 0) == 0, vls += x.rfind("ET_VLS", 0) == 0;
    ASSERT_FALSE(msgs.empty());
    EXPECT_EQ(msgs.front(), "ET_CAL 9");
    EXPECT_EQ(pnt, 9);
    EXPECT_EQ(chg, 9);
    EXPECT_NE(std::find(msgs.begin(), msgs.end(), "ET_FIN"), msgs.end());
    EXPECT_EQ(vls, 2) << "one validation line per eye";
    EXPECT_GT(r.gaze.size(), 100u) << "samples kept flowing during calibration";
}

TEST(SmiE2E, DroppedDatagramsGarbageAndDisconnect) {
    Ports p;
    auto o = emu(p);
    o.faults.drop_every = 10;
    o.faults.garbage_every_s = 0.1;
    o.faults.disconnect_at_s = 0.5;
    o.faults.reconnect_ms = 500;
    sim::SmiEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    Running r(adaptor(p, ", ping_timeout_ms=300"));
    sleep_ms(2000);
    r.finish();
    b.finish();
    EXPECT_GE(r.lost_events(), 1u);
    ASSERT_GT(r.gaze.size(), 100u);
    // Samples on both sides of the outage, and no garbage became a sample.
    int64_t gap = 0;
    for (size_t i = 1; i < r.gaze.size(); ++i) gap = std::max(gap, r.gaze[i].h.t_host_ns - r.gaze[i - 1].h.t_host_ns);
    EXPECT_GT(gap, 400'000'000);
    for (auto& g : r.gaze)
        for (auto& eye : g.eye) EXPECT_TRUE(eye.valid == FOVEA_EYE_BLINK || (eye.valid & FOVEA_EYE_GAZE));
}

TEST(SmiE2E, AbsentTrackerFailsOpenCleanly) {
    Ports p;
    auto a = adaptor(p, ", ping_timeout_ms=200");
    try {
        a->open();
        FAIL();
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("ET_PNG"), std::string::npos) << e.what();
    }
}

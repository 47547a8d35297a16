// The skeleton driver end to end over a real pty: the test plays the device
// (answers "S" with "OK", streams encoded lines), the adaptor runs under the
// shared device loop; what it publishes must be what the device sent, and a
// device that never answers is lost and retried, not hung on. Under fovead
// the device reaches "streaming" and its gaze stream is marked active.
#include <gtest/gtest.h>

#include <cmath>

#include "daemon_process.h"
#include "e2e_util.h"
#include "fovea/fovea.hpp"
#include "pty.h"
#include "skeleton/codec.h"

using namespace fovea;
using namespace fovea::test;

namespace {

std::unique_ptr<Adaptor> adaptor(const std::string& path) {
    return sim::make_adaptor(fmt::format("{{driver=\"skeleton\", path=\"{}\", rate_hz=250, timeout_ms=300}}", path));
}

// Waits for "S\n", answers OK with the first sample, then sends the rest at ~250 Hz.
void play_device(sim::Pty& pty, int n, bool answer, const std::atomic<bool>& stop) {
    std::string got;
    char b[64];
    while (!stop && got.find("S\n") == std::string::npos) {
        size_t k = pty.read_some(b, sizeof b, 50);
        got.append(b, k);
    }
    if (stop || !answer) return;
    for (int i = 0; i < n && !stop; ++i) {
        // The first sample goes out with the OK, in one write: a real device
        // streams right after answering, and the host reads both at once.
        std::string l = (i == 0 ? "OK\n" : "") + skeleton::encode({4000 * i, 100.0 + i, 50.0 + 0.5 * i, 3.0});
        pty.write_all(l.data(), l.size());
        sleep_ms(4);
    }
}

TEST(SkeletonE2E, EverySampleTheDeviceSendsArrivesInOrder) {
    sim::Pty pty(unique_path("skel"));
    pty.open();
    Background dev([&](std::atomic<bool>& stop) { play_device(pty, 100, true, stop); });
    Running r(adaptor(pty.path()));
    for (int i = 0; i < 200; ++i) {
        {
            std::lock_guard<std::mutex> l(r.m);
            if (r.gaze.size() >= 100) break;
        }
        sleep_ms(20);
    }
    r.finish();
    dev.finish();
    std::lock_guard<std::mutex> l(r.m);
    ASSERT_EQ(r.gaze.size(), 100u);
    for (size_t i = 0; i < r.gaze.size(); ++i) {
        const fovea_gaze_sample& s = r.gaze[i];
        EXPECT_EQ(s.h.t_device_ns, int64_t(4000 * i) * 1000);
        EXPECT_EQ(s.eye[FOVEA_EYE_LEFT].valid, 0u); // monocular
        EXPECT_FLOAT_EQ(s.eye[FOVEA_EYE_RIGHT].x_px, float(100.0 + double(i)));
        EXPECT_FLOAT_EQ(s.eye[FOVEA_EYE_RIGHT].y_px, float(50.0 + 0.5 * double(i)));
        EXPECT_FLOAT_EQ(s.eye[FOVEA_EYE_RIGHT].pupil_mm, 3.0f);
    }
    EXPECT_EQ(r.lost_events(), 0u);
    EXPECT_TRUE(r.has_status("\"state\":\"streaming\"")) << "run() must report STREAMING";
}

TEST(SkeletonE2E, ADeviceThatNeverAnswersIsLostAndRetried) {
    sim::Pty pty(unique_path("skel-mute"));
    pty.open();
    Background dev([&](std::atomic<bool>& stop) { play_device(pty, 0, false, stop); });
    Running r(adaptor(pty.path()));
    for (int i = 0; i < 100 && r.lost_events() == 0; ++i) sleep_ms(20);
    r.finish();
    dev.finish();
    EXPECT_GE(r.lost_events(), 1u);
    EXPECT_TRUE(r.has_status("\"code\":110")); // ETIMEDOUT: no OK to the start command
    std::lock_guard<std::mutex> l(r.m);
    EXPECT_TRUE(r.gaze.empty());
}

std::string device_state(DaemonProcess& d, const std::string& name) {
    const nlohmann::json st = d.status(); // kept: a range-for over a temporary's member dangles
    for (auto& dev : st["devices"])
        if (dev["name"] == name) return dev["state"];
    return "?";
}

// fovead marks a device's streams active only on its STREAMING report: the
// gaze stream of a delivering skeleton must say so, and the device too.
TEST(SkeletonE2E, UnderFoveadTheDeviceStreamsAndItsGazeStreamIsActive) {
    sim::Pty pty(unique_path("skel-d"));
    pty.open();
    Background dev([&](std::atomic<bool>& stop) { play_device(pty, 5000, true, stop); });
    DaemonProcess d(fmt::format("[udp]\nport = 0\n\n[[device]]\nname = \"skel\"\ndriver = \"skeleton\"\n"
                                "path = \"{}\"\nrate_hz = 250\ntimeout_ms = 2000\n",
                                pty.path()));
    fovea::Client c(d.runtime());
    auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
    std::vector<fovea_gaze_sample> buf(256);
    size_t got = 0;
    EXPECT_TRUE(eventually([&] { return (got += r.read_new(buf).size()) >= 10; }, std::chrono::seconds(10)))
        << "no gaze from the skeleton through fovead";
    EXPECT_TRUE(eventually([&] { return device_state(d, "skel") == "streaming"; }, std::chrono::seconds(10)))
        << "device state " << device_state(d, "skel");
    EXPECT_TRUE(eventually([&] { return c.streams().at(FOVEA_STREAM_GAZE).active == 1; }, std::chrono::seconds(5)))
        << "the gaze stream's ACTIVE flag stays unset";
}

} // namespace

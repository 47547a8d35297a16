// Fovea's calibration on emulator truth: an uncalibrated device (raw
// pupil-CR only, 0.2 deg noise) looks at a scripted 3x3 grid; the test sends
// each target's window, the daemon fits the map, applies it, and validation
// on the next pass over the grid reports the accuracy of the recovered gaze.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>

#include <fmt/format.h>

#include "daemon_process.h"
#include "fovea/fovea.hpp"

using namespace fovea::test;
using namespace std::chrono_literals;

namespace {

constexpr int kDwellMs = 600;
const double kGrid[3] = {0.2, 0.5, 0.8}; // the usual 20 % margins of a 9-point grid

std::string grid_config() {
    std::string script;
    for (int i = 0; i < 9; ++i)
        script += fmt::format("{}{{x = {}, y = {}, dwell_ms = {}}}", i ? ", " : "", kGrid[i % 3], kGrid[i / 3], kDwellMs);
    return fmt::format(R"([udp]
port = 0 # tests run in parallel: never the fixed port

[[device]]
name = "raw-tracker"
driver = "synthetic"
mode = "scripted"
output = "raw"
rate_hz = 250
noise_deg = 0.2
script = [{}]
)", script);
}

// Device time of the newest gaze sample.
int64_t device_now(fovea::Client& c) {
    auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
    auto g = r.latest();
    return g ? g->h.t_device_ns : 0;
}

// Sends target i of pass `pass` once the observer has left it.
nlohmann::json add_target(Control& ctl, fovea::Client& c, const char* cmd, int pass, int i) {
    const int64_t ms = 1'000'000;
    const int64_t t0 = (int64_t(pass) * 9 + i) * kDwellMs * ms; // the script starts at device time 0
    while (device_now(c) < t0 + kDwellMs * ms) std::this_thread::sleep_for(20ms);
    return ctl.request({{"cmd", cmd}, {"action", "add"}, {"x", kGrid[i % 3]}, {"y", kGrid[i / 3]},
                        {"clock", "device"}, {"from_ns", t0 + 250 * ms}, {"to_ns", t0 + (kDwellMs - 20) * ms}});
}

} // namespace

TEST(Calibration, RecoversGazeFromTheRawMeasureAndValidates) {
    DaemonProcess d(grid_config());
    fovea::Client c(d.runtime());
    Control ctl(d.runtime());
    {   // Uncalibrated: no screen gaze at all.
        auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
        ASSERT_TRUE(eventually([&] { return r.latest().has_value(); })) << "the tracker's first sample";
        auto g = r.latest();
        EXPECT_FALSE(g->eye[0].valid & FOVEA_EYE_GAZE);
        EXPECT_TRUE(g->eye[0].valid & FOVEA_EYE_RAW);
    }
    for (int i = 0; i < 9; ++i) {
        auto r = add_target(ctl, c, "calibrate", 0, i);
        ASSERT_EQ(r["ok"], true) << r.dump();
        EXPECT_GT(r["samples"]["left"].get<int>(), 60);
    }
    auto fit = ctl.request({{"cmd", "calibrate"}, {"action", "compute"}, {"apply", true}});
    ASSERT_EQ(fit["ok"], true) << fit.dump();
    for (const char* eye : {"left", "right"}) {
        SCOPED_TRACE(eye);
        EXPECT_EQ(fit["eyes"][eye]["ok"], true);
        EXPECT_LE(fit["eyes"][eye]["residual_mean_deg"].get<double>(), 0.1) << fit.dump();
        EXPECT_LT(fit["eyes"][eye]["condition"].get<double>(), 1e4);
    }
    // Calibrated: screen gaze appears, and validation on the second pass measures it.
    EXPECT_TRUE(eventually([&] {
        auto g = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE).latest();
        return g && (g->eye[0].valid & FOVEA_EYE_GAZE);
    }));
    for (int i = 0; i < 9; ++i) ASSERT_EQ(add_target(ctl, c, "validate", 1, i)["ok"], true);
    auto v = ctl.request({{"cmd", "validate"}, {"action", "compute"}});
    ASSERT_EQ(v["ok"], true) << v.dump();
    for (const char* eye : {"left", "right"}) {
        SCOPED_TRACE(eye);
        const auto& e = v["eyes"][eye];
        EXPECT_LE(e["accuracy_mean_deg"].get<double>(), 0.2) << v.dump();
        EXPECT_LE(e["accuracy_max_deg"].get<double>(), 0.4);
        // Precision is the injected noise: RMS sample-to-sample of 0.2 deg per axis is about 0.4 deg.
        EXPECT_NEAR(e["rms_s2s_mean_deg"].get<double>(), 0.4, 0.1);
        EXPECT_EQ(e["grade"], "GOOD");
    }
    EXPECT_EQ(v["calibrated_by_fovea"], true);
    // Clearing the map brings the raw-only output back.
    ASSERT_EQ(ctl.request({{"cmd", "calibrate"}, {"action", "clear"}})["ok"], true);
    EXPECT_TRUE(eventually([&] {
        auto g = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE).latest();
        return g && !(g->eye[0].valid & FOVEA_EYE_GAZE);
    }));
}

TEST(Calibration, BadRequestsAreRefusedWithReasons) {
    DaemonProcess d(grid_config());
    Control ctl(d.runtime());
    auto err = [&](nlohmann::json req, const std::string& needle) {
        auto r = ctl.request(req);
        EXPECT_EQ(r["ok"], false) << req.dump();
        EXPECT_NE(r["error"].get<std::string>().find(needle), std::string::npos) << r.dump();
    };
    err({{"cmd", "calibrate"}, {"action", "frobnicate"}}, "\"action\" must be");
    err({{"cmd", "calibrate"}, {"action", "add"}, {"x", 0.5}}, "\"y\" must be a number");
    err({{"cmd", "calibrate"}, {"action", "add"}, {"x", 0.5}, {"y", 0.5}, {"from_ns", 10}, {"to_ns", 5}}, "after");
    err({{"cmd", "calibrate"}, {"action", "add"}, {"x", 0.5}, {"y", 0.5}, {"from_ns", 1}, {"to_ns", 2}}, "no samples");
    err({{"cmd", "calibrate"}, {"action", "compute"}}, "no eye could be calibrated");
    // Every field of the wrong type or range names its key and what it must
    // be (before: a JSON library message naming no key; 1e300 cast to
    // INT64_MIN and a false "must be after").
    const nlohmann::json add = {{"cmd", "calibrate"}, {"action", "add"}, {"x", 0.5}, {"y", 0.5}, {"from_ns", 1}, {"to_ns", 2}};
    auto with = [&](const char* key, nlohmann::json v) {
        nlohmann::json r = add;
        r[key] = std::move(v);
        return r;
    };
    err(with("from_ns", 1e300), "\"from_ns\" must be a time in nanoseconds within +-9.2e18");
    err(with("to_ns", -1e19), "\"to_ns\" must be a time in nanoseconds within +-9.2e18");
    err(with("x", "middle"), "\"x\" must be a number");
    err(with("clock", 3), "\"clock\" must be a string");
    err(with("clock", "wall"), "\"clock\" must be \"host\" or \"device\"");
    err({{"cmd", "calibrate"}, {"action", "compute"}, {"apply", "yes"}}, "\"apply\" must be true or false");
    err({{"cmd", "calibrate"}, {"action", 7}}, "\"action\" must be add, compute, reset, clear or status");
    err({{"cmd", "validate"}, {"action", true}}, "\"action\" must be add, compute, reset");
    err({{"cmd", "validate"}, {"action", "compute"}}, "no validation targets");
    EXPECT_EQ(ctl.request({{"cmd", "ping"}})["ok"], true);
}

TEST(Calibration, CliValidationMeasuresAKnownOffset) {
    // The observer stares at the centre: the centre target is hit exactly and
    // each corner target at (0.2, 0.2)... is off by atan(0.1827 m / 0.65 m).
    DaemonProcess d("[udp]\nport = 0\n[[device]]\ndriver = \"synthetic\"\nmode = \"constant\"\nx = 0.5\ny = 0.5\n");
    std::string cmd = bin("fovea") + " validate --json --points 5 --dwell-ms 250 --settle-ms 50 --runtime-dir " + d.runtime();
    FILE* p = popen(cmd.c_str(), "r");
    std::string last;
    char buf[8192];
    int targets = 0;
    while (fgets(buf, sizeof buf, p)) {
        last = buf;
        targets += last.find("\"target\"") != std::string::npos;
    }
    ASSERT_EQ(pclose(p), 0);
    EXPECT_EQ(targets, 5);
    auto r = nlohmann::json::parse(last);
    ASSERT_EQ(r["ok"], true) << last;
    const double corner = std::atan(std::hypot(0.3 * 0.53, 0.3 * 0.30) / 0.65) * 180 / M_PI;
    for (const char* eye : {"left", "right"}) {
        const auto& t = r["eyes"][eye]["targets"];
        ASSERT_EQ(t.size(), 5u);
        EXPECT_NEAR(t[0]["accuracy_deg"].get<double>(), 0, 0.05);
        for (int i = 1; i < 5; ++i) EXPECT_NEAR(t[i]["accuracy_deg"].get<double>(), corner, 0.05);
        EXPECT_NEAR(r["eyes"][eye]["accuracy_max_deg"].get<double>(), corner, 0.05);
    }
}

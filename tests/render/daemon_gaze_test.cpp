// --gaze daemon end to end: a real fovead (scripted synthetic tracker
// alternating between two targets) feeds fovea-view through libfovea; the
// gaze the renderer used (--record) must visit both targets.
#include "daemon_process.h"
#include "gaze_source.h"
#include "head_pose.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

using namespace fovea;

namespace {

// Radiosity bakes of the fovea-view runs go to the build tree, not the user's cache.
const bool kCache = (setenv("XDG_CACHE_HOME", FOVEA_BIN_DIR "/../test-cache", 0), true);

constexpr double kAx = 0.25, kAy = 0.5, kBx = 0.75, kBy = 0.3;

std::string config() {
    std::ostringstream o;
    o << "[udp]\nport = 0\n\n[[device]]\nname = \"scripted\"\ndriver = \"synthetic\"\nmode = \"scripted\"\n"
      << "rate_hz = 500\nnoise_deg = 0\nscript = [{x = " << kAx << ", y = " << kAy << ", dwell_ms = 300}, {x = " << kBx
      << ", y = " << kBy << ", dwell_ms = 300}]\n";
    return o.str();
}

} // namespace

TEST(DaemonGaze, RendererFollowsTheDaemonsGaze) {
    test::DaemonProcess d(config());
    test::TempDir tmp;
    const std::string rec = tmp.path + "/gaze.txt";
    const std::string cmd = "FOVEA_RUNTIME_DIR=" + d.runtime() + " " + test::bin("fovea-view") +
                            " --headless --scene room --size 160x90 --frames 200 --gaze daemon --record " + rec +
                            " > " + tmp.path + "/out.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_file(tmp.path + "/out.log");
    const auto samples = render::parse_gaze_script(test::read_file(rec), rec);
    int near_a = 0, near_b = 0;
    for (const auto& s : samples) {
        near_a += std::hypot(s.filtered.x - kAx, s.filtered.y - kAy) < 0.03;
        near_b += std::hypot(s.filtered.x - kBx, s.filtered.y - kBy) < 0.03;
    }
    EXPECT_GT(near_a, 5) << samples.size() << " samples";
    EXPECT_GT(near_b, 5) << samples.size() << " samples";
}

// --runtime-dir, as fovead and fovea take it: it names the daemon ahead of
// $FOVEA_RUNTIME_DIR, here an empty folder, so only the flag can find it.
TEST(DaemonGaze, RuntimeDirFlagNamesTheDaemon) {
    test::DaemonProcess d(config());
    test::TempDir tmp;
    const std::string rec = tmp.path + "/gaze.txt";
    const std::string view = "FOVEA_RUNTIME_DIR=" + tmp.path + " " + test::bin("fovea-view") +
                             " --headless --scene room --no-radiosity --no-glints --no-dof --size 96x54";
    const std::string daemon_run = view + " --frames 200 --gaze daemon --record " + rec;
    EXPECT_NE(std::system((daemon_run + " > " + tmp.path + "/env.log 2>&1").c_str()), 0) << "no daemon there";
    EXPECT_NE(test::read_file(tmp.path + "/env.log").find("fovea_open"), std::string::npos)
        << test::read_file(tmp.path + "/env.log");
    ASSERT_EQ(std::system((daemon_run + " --runtime-dir " + d.runtime() + " > " + tmp.path + "/out.log 2>&1").c_str()), 0)
        << test::read_file(tmp.path + "/out.log");
    int on_target = 0;
    for (const auto& s : render::parse_gaze_script(test::read_file(rec), rec))
        on_target += std::hypot(s.filtered.x - kAx, s.filtered.y - kAy) < 0.03 ||
                     std::hypot(s.filtered.x - kBx, s.filtered.y - kBy) < 0.03;
    EXPECT_GT(on_target, 5) << "the gaze used must be the daemon's";
    // Without a daemon source the flag would do nothing: refused, naming why.
    const int rc = std::system((view + " --gaze fixed:0.5,0.5 --runtime-dir " + d.runtime() + " > " + tmp.path +
                                "/fixed.log 2>&1")
                                   .c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2);
    EXPECT_NE(test::read_file(tmp.path + "/fixed.log").find("--runtime-dir names the daemon"), std::string::npos);
}

// --head daemon end to end: the Flock of Birds emulator on a pty (its head
// model turns +-20 deg in azimuth at 0.2 Hz), a real fovead owning it, and
// fovea-view reading the head-pose stream through libfovea. The head angles
// the renderer used (--record-head) start at the reference pose and follow
// the emulator's turning head.
TEST(DaemonHead, CameraFollowsTheFlockThroughTheDaemon) {
    test::TempDir tmp;
    const std::string link = tmp.path + "/fob";
    const pid_t sim = test::spawn({test::bin("fovea-sim"), "fob", "--link", link, "--rate", "100", "--baud", "115200"},
                                  tmp.path + "/sim.log");
    ASSERT_GT(sim, 0);
    for (int i = 0; i < 200 && !std::filesystem::exists(link); ++i) usleep(20000);
    ASSERT_TRUE(std::filesystem::exists(link)) << test::read_file(tmp.path + "/sim.log");
    {
        test::DaemonProcess d("[udp]\nport = 0\n\n[[device]]\nname = \"head\"\ndriver = \"fob\"\npath = \"" + link +
                              "\"\nbaud = 115200\nboot_ms = 0\nrts_ms = 0\ntimeout_ms = 300\n");
        const std::string rec = tmp.path + "/head.txt";
        // 2.5 s of real time (daemon input runs on the wall clock). --runtime-dir, not the
        // environment (an empty folder here), names the daemon of --head daemon.
        const std::string cmd = "FOVEA_RUNTIME_DIR=" + tmp.path + " " + test::bin("fovea-view") +
                                " --headless --scene room --no-radiosity --no-glints --no-dof --size 96x54 --frames 100000 "
                                "--gaze fixed:0.5,0.5 --head daemon --runtime-dir " + d.runtime() +
                                " --record-head " + rec + " > " + tmp.path +
                                "/out.log 2>&1 & VP=$!; sleep 2.5; kill -INT $VP; wait $VP";
        std::system(cmd.c_str());
        const std::string text = test::read_file(rec);
        ASSERT_FALSE(text.empty()) << test::read_file(tmp.path + "/out.log");
        const auto s = render::parse_head_script(text, rec);
        ASSERT_GT(s.size(), 10u) << test::read_file(tmp.path + "/out.log");
        EXPECT_NEAR(s.front().angles_deg.x, 0, 0.5) << "the first pose is the reference";
        float lo = 1e9f, hi = -1e9f;
        for (const auto& p : s) {
            lo = std::min(lo, p.angles_deg.x);
            hi = std::max(hi, p.angles_deg.x);
            EXPECT_LT(std::abs(p.angles_deg.x), 45) << "the emulator turns at most 20 deg each way";
        }
        EXPECT_GT(hi - lo, 3.0f) << "the view must turn with the head";
    }
    kill(sim, SIGTERM);
    waitpid(sim, nullptr, 0);
}

// --predict / --display-error end to end: a real fovead with two synthetic
// trackers on the same observer path (the bench's set-up, scripts/
// bench_display_gaze.sh, noise-free here), fovea-view reading gaze.predicted
// and the twin's gaze@truth. At zero latency the renderer's gaze is the
// newest sample of the same path, so every estimate lies within a saccade's
// few-ms step of the truth: this checks that the twin lines up in time and
// that the prediction was used (not the fallback), not how good it is
// (that is the bench's business).
TEST(DaemonGaze, DisplayErrorAgainstTheTwinTracker) {
    std::string cfg = "[udp]\nport = 0\n\n";
    for (const char* name : {"eye", "truth"})
        cfg += std::string("[[device]]\nname = \"") + name + "\"\ndriver = \"synthetic\"\nmode = \"random\"\nrate_hz = 500\n"
               "seed = 7\nnoise_deg = 0\nprimary = " + (name == std::string("eye") ? "true" : "false") + "\n\n";
    test::DaemonProcess d(cfg);
    test::TempDir tmp;
    const std::string out = tmp.path + "/display.json";
    const std::string cmd = "FOVEA_RUNTIME_DIR=" + d.runtime() + " " + test::bin("fovea-view") +
                            " --headless --scene room --no-radiosity --no-glints --no-dof --size 96x54 --frames 100000"
                            " --gaze daemon --predict 20 --display-error " + out + " > " + tmp.path +
                            "/out.log 2>&1 & VP=$!; sleep 4; kill -INT $VP; wait $VP";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_file(tmp.path + "/out.log");
    const auto j = nlohmann::json::parse(test::read_file(out));
    ASSERT_GT(j["frames"].get<int>(), 10) << j.dump();
    const auto& l0 = j["latencies"][0];
    ASSERT_EQ(l0["latency_ms"].get<double>(), 0.0);
    ASSERT_GT(l0["frames_scored"].get<int>(), 10) << j.dump();
    EXPECT_LT(l0["prediction_fallbacks"].get<int>(), l0["frames_scored"].get<int>() / 2) << j.dump();
    EXPECT_LT(l0["raw"]["median_deg"].get<double>(), 0.2) << "the twin must line up in time: " << j.dump();
    EXPECT_LT(l0["predicted"]["median_deg"].get<double>(), 0.3) << j.dump();
}

// --gaze daemon end to end: a real fovead (scripted synthetic tracker
// alternating between two targets) feeds fovea-view through libfovea; the
// gaze the renderer used (--record) must visit both targets.
#include "daemon_process.h"
#include "gaze_source.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace fovea;

namespace {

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

// Mouse adaptor over a FIFO carrying evdev input_event records (no
// /dev/input here; the read path is the real one, the refused ioctls are
// tolerated). Relative motion becomes gaze; the writer closing is EOF.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>

#include "e2e_util.h"
#include "mouse/codec.h"

using namespace fovea;
using namespace fovea::test;

TEST(MouseE2E, PointerMotionBecomesGazeAndEofIsLost) {
    std::string fifo = unique_path("mouse") + ".fifo";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    Running r(sim::make_adaptor(fmt::format("{{driver=\"mouse\", path=\"{}\"}}", fifo)));
    int w = ::open(fifo.c_str(), O_WRONLY);
    ASSERT_GE(w, 0);
    auto ev = [&](uint16_t t, uint16_t c, int32_t v) {
        uint8_t b[mouse::kEventBytes];
        mouse::encode_event(t, c, v, mono_ns(), b);
        ASSERT_EQ(::write(w, b, sizeof b), ssize_t(sizeof b));
    };
    for (int i = 0; i < 10; ++i) {
        ev(EV_REL, REL_X, 10);
        ev(EV_REL, REL_Y, -5);
        ev(EV_SYN, SYN_REPORT, 0);
        sleep_ms(5);
    }
    sleep_ms(100);
    ::close(w); // the device goes away
    sleep_ms(200);
    r.finish();
    ASSERT_EQ(r.gaze.size(), 10u);
    EXPECT_FLOAT_EQ(r.gaze.back().eye[0].x_px, 960 + 100);
    EXPECT_FLOAT_EQ(r.gaze.back().eye[1].y_px, 540 - 50);
    EXPECT_EQ(r.gaze.back().h.t_device_ns, FOVEA_TIME_NONE) << "a FIFO cannot switch the event clock";
    EXPECT_GE(r.lost_events(), 1u);
    unlink(fifo.c_str());
}

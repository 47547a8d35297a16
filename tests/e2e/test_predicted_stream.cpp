// gaze.predicted through a real daemon: computed once a client asks, one
// record per raw sample, and what fovea::predict_gaze makes of it lands on
// the scripted targets (fixations) and, mid-saccade, a landing point ahead
// of the eye toward the target. (How far ahead is the stage test's business:
// the daemon's default saccade profile is the one cross-validated on real
// saccades, not the model's minimum jerk; docs/accuracy.md §7.)
#include <gtest/gtest.h>

#include <cmath>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "scripted.h"

using namespace fovea::test;
using namespace std::chrono_literals;

TEST(PredictedStream, PredictsTheScriptedGaze) {
    DaemonProcess d(scripted_config(500));
    fovea::Client c(d.runtime());
    const uint32_t id = c.stream("gaze.predicted"); // a protocol 1.1 stream: found by name
    c.subscribe(id);
    auto r = c.reader<fovea_gaze_prediction>(id);
    std::vector<fovea_gaze_prediction> recs, buf(256);
    const auto until = std::chrono::steady_clock::now() + 2500ms;
    while (std::chrono::steady_clock::now() < until) {
        r.wait(50ms);
        for (auto& x : r.read_new(buf)) recs.push_back(x);
    }
    ASSERT_GT(recs.size(), 500u);
    size_t fix = 0, fix_on_target = 0, landing = 0, landing_on_target = 0;
    for (auto& p : recs) {
        ASSERT_EQ(p.h.type, FOVEA_REC_GAZE_PREDICTION);
        ASSERT_TRUE(p.valid & FOVEA_PRED_VALID) << "noise-free scripted gaze is always valid";
        const auto e = fovea::predict_gaze(p, p.t0_ns + 10'000'000);
        ASSERT_TRUE(e.has_value());
        if (p.phase == FOVEA_PRED_FIXATION) {
            ++fix;
            fix_on_target += target_distance(e->x_norm, e->y_norm) < 0.01;
        }
        // Past the saccade's middle the landing point is the next target.
        if (p.phase == FOVEA_PRED_SACCADE && p.t0_ns - p.saccade_onset_ns > (p.landing_ns - p.saccade_onset_ns) / 2) {
            ++landing;
            // The target the saccade heads for: the one farther from where it started.
            const double ox = p.onset_x_px / p.screen_w_px, oy = p.onset_y_px / p.screen_h_px;
            const bool to_b = std::hypot(ox - kTargetA.x, oy - kTargetA.y) < std::hypot(ox - kTargetB.x, oy - kTargetB.y);
            const double tx = to_b ? kTargetB.x : kTargetA.x, ty = to_b ? kTargetB.y : kTargetA.y;
            const double cx = p.x_px / p.screen_w_px, cy = p.y_px / p.screen_h_px;
            const double lx = p.landing_x_px / p.screen_w_px, ly = p.landing_y_px / p.screen_h_px;
            landing_on_target += (lx - cx) * (tx - cx) + (ly - cy) * (ty - cy) > 0;
        }
    }
    EXPECT_GT(fix, recs.size() / 2);
    EXPECT_GT(fix_on_target, fix * 9 / 10);
    ASSERT_GT(landing, 4u) << "a 24 deg saccade per scripted dwell";
    EXPECT_GT(landing_on_target, landing * 9 / 10);
}

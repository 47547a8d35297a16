// The science stages inside the daemon: gaze.3d recovers the configured
// vergence depth and events report the scripted saccades, each computed only
// once a client asks for it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "scripted.h"

using namespace fovea::test;
using namespace std::chrono_literals;

namespace {

// Reads the stream until `enough` holds of what arrived, or 15 s: a deadline,
// not a window, so a slow daemon (sanitizers, a loaded host) is not a failure.
template <typename Rec, typename Enough>
std::vector<Rec> collect(fovea::Client& c, uint32_t stream, Enough enough) {
    c.subscribe(stream);
    auto r = c.reader<Rec>(stream);
    std::vector<Rec> out, buf(256);
    auto until = std::chrono::steady_clock::now() + 15s;
    while (!enough(out) && std::chrono::steady_clock::now() < until) {
        r.wait(50ms);
        for (auto& x : r.read_new(buf)) out.push_back(x);
    }
    return out;
}

// Offsets of the scripted saccades (> 5 deg) and of fixations longer than 200 ms.
int big_saccades(const std::vector<fovea_event>& evs) {
    int n = 0;
    for (auto& e : evs) n += e.phase == FOVEA_PHASE_OFFSET && e.event_type == FOVEA_EVENT_SACCADE && e.amplitude_deg > 5;
    return n;
}
int long_fixations(const std::vector<fovea_event>& evs) {
    int n = 0;
    for (auto& e : evs) n += e.phase == FOVEA_PHASE_OFFSET && e.event_type == FOVEA_EVENT_FIXATION && e.duration_ms > 200;
    return n;
}

} // namespace

namespace {

// Where the scripted observer fixates, in the head frame (metres, x right, y
// up, -z forward, origin between the eyes): the point at `depth` along the
// view axis on the line of sight through the target (the synthetic tracker's
// model, adaptors/synthetic/observer; the default [screen]: 0.53 x 0.30 m at 0.65 m).
std::array<double, 3> fixation_point(ScriptTarget t, double depth) {
    const double w_m = 0.53, h_m = 0.30, dist_m = 0.65;
    return {(t.x - 0.5) * w_m * depth / dist_m, -(t.y - 0.5) * h_m * depth / dist_m, -depth};
}

double angle_deg(const float a[3], const std::array<double, 3>& b) {
    const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double na = std::hypot(a[0], a[1], a[2]), nb = std::hypot(b[0], b[1], b[2]);
    return std::acos(std::clamp(dot / (na * nb), -1.0, 1.0)) * 180 / M_PI;
}

} // namespace

TEST(DerivedStreams, Gaze3DRecoversTheVergenceDepth) {
    for (double depth : {0.65, 1.2}) {
        SCOPED_TRACE(depth);
        DaemonProcess d(scripted_config(500, fmt::format("vergence_depth_m = {}", depth)));
        fovea::Client c(d.runtime());
        const std::array<double, 3> truth[2] = {fixation_point(kTargetA, depth), fixation_point(kTargetB, depth)};
        // Samples that look at a target (its direction within 0.3 deg: the
        // direction does not depend on the depth), by target.
        auto at_target = [&](const std::vector<fovea_gaze3d>& v, int k) {
            std::vector<double> out;
            for (auto& r : v)
                if ((r.h.flags & FOVEA_G3D_VALID) && angle_deg(r.point, truth[k]) < 0.3) out.push_back(r.depth_m);
            return out;
        };
        auto recs = collect<fovea_gaze3d>(
            c, FOVEA_STREAM_GAZE_3D, [&](auto& v) { return at_target(v, 0).size() > 200 && at_target(v, 1).size() > 200; });
        for (auto& r : recs) {
            ASSERT_TRUE(std::isfinite(r.depth_m) && std::isfinite(r.point[2]));
            EXPECT_EQ(r.method, uint32_t(FOVEA_VERGENCE_FILTERED));
        }
        for (int k = 0; k < 2; ++k) {
            SCOPED_TRACE(k == 0 ? "target A" : "target B");
            auto depths = at_target(recs, k);
            ASSERT_GT(depths.size(), 200u) << "too few samples look at the target";
            std::nth_element(depths.begin(), depths.begin() + long(depths.size() / 2), depths.end());
            // Depth is the distance from between the eyes: eccentric targets sit farther than `depth`.
            const double want = std::hypot(truth[k][0], truth[k][1], truth[k][2]);
            EXPECT_NEAR(depths[depths.size() / 2], want, 0.01 * want);
        }
    }
}

TEST(DerivedStreams, EventsReportTheScriptedSaccades) {
    DaemonProcess d(scripted_config(500));
    fovea::Client c(d.runtime());
    // Five scripted dwells' worth (one saccade every 400 ms), checked below.
    auto evs = collect<fovea_event>(c, FOVEA_STREAM_EVENTS,
                                    [](auto& v) { return big_saccades(v) >= 5 && long_fixations(v) >= 4; });
    // Targets A (0.25, 0.5) and B (0.75, 0.3) on a 0.53 x 0.30 m screen at 0.65 m: about 23.6 deg apart.
    int saccades = 0, fixations = 0;
    for (auto& e : evs) {
        if (e.phase != FOVEA_PHASE_OFFSET) continue;
        EXPECT_TRUE(std::isfinite(e.duration_ms) && std::isfinite(e.amplitude_deg));
        if (e.event_type == FOVEA_EVENT_SACCADE && e.amplitude_deg > 5) {
            ++saccades;
            EXPECT_NEAR(e.amplitude_deg, 23.6, 3.5);
            EXPECT_GT(e.peak_velocity_dps, 300);
        }
        if (e.event_type == FOVEA_EVENT_FIXATION && e.duration_ms > 200) {
            ++fixations;
            EXPECT_LT(target_distance(e.centroid_x_norm, e.centroid_y_norm), 0.01);
        }
    }
    EXPECT_GE(saccades, 4) << "one saccade every 400 ms";
    EXPECT_GE(fixations, 3);
}

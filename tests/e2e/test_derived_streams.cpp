// The science stages inside the daemon: gaze.3d recovers the configured
// vergence depth and events report the scripted saccades, each computed only
// once a client asks for it.
#include <gtest/gtest.h>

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

TEST(DerivedStreams, Gaze3DRecoversTheVergenceDepth) {
    for (double depth : {0.65, 1.2}) {
        SCOPED_TRACE(depth);
        DaemonProcess d(scripted_config(500, fmt::format("vergence_depth_m = {}", depth)));
        fovea::Client c(d.runtime());
        auto recs = collect<fovea_gaze3d>(c, FOVEA_STREAM_GAZE_3D, [](auto& v) { return v.size() > 400; });
        ASSERT_GT(recs.size(), 400u);
        std::vector<double> depths;
        for (auto& r : recs) {
            ASSERT_TRUE(std::isfinite(r.depth_m) && std::isfinite(r.point[2]));
            EXPECT_EQ(r.method, uint32_t(FOVEA_VERGENCE_FILTERED));
            if (r.h.flags & FOVEA_G3D_VALID) depths.push_back(r.depth_m);
        }
        std::nth_element(depths.begin(), depths.begin() + long(depths.size() / 2), depths.end());
        // Eccentric targets sit a little farther than the straight-ahead depth.
        EXPECT_NEAR(depths[depths.size() / 2], depth * 1.04, depth * 0.06);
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

// The display-time foveal error of fovea-view's --display-error (issue 13):
// against a truth that moves at a constant speed, a pursuit prediction of that
// speed has no error at any latency, the newest sample lags by speed x
// latency, and an invalid prediction falls back to the filtered gaze (as the
// renderer does) and is counted.
#include "display_gaze.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace fovea::render;

namespace {

constexpr double kW = 1000, kH = 500, kDegPerPx = 0.02, kSpeedPx = 500; // 10 deg/s to the right
constexpr int64_t kOffset = 5'000'000'000;                               // host clock - model clock

double truth_x(int64_t t_model_ns) { return 100 + kSpeedPx * double(t_model_ns) * 1e-9; }

fovea_gaze_prediction pursuit(int64_t t0_host_ns, bool valid) {
    fovea_gaze_prediction p{};
    p.h.type = FOVEA_REC_GAZE_PREDICTION;
    p.h.size = sizeof p;
    p.t0_ns = t0_host_ns;
    p.x_px = static_cast<float>(truth_x(t0_host_ns - kOffset));
    p.y_px = 250;
    p.vx_px_s = static_cast<float>(kSpeedPx);
    p.phase = FOVEA_PRED_PURSUIT;
    p.valid = valid ? FOVEA_PRED_VALID : 0;
    p.max_horizon_ms = 100;
    p.confidence = 1;
    p.deg_per_px = static_cast<float>(kDegPerPx);
    p.screen_w_px = static_cast<float>(kW);
    p.screen_h_px = static_cast<float>(kH);
    return p;
}

} // namespace

TEST(DisplayError, PredictionRemovesTheLagOfAKnownMotion) {
    DisplayErrorLog log;
    for (int64_t t = 0; t <= 2'000'000'000; t += 2'000'000)
        log.add_truth({t, {static_cast<float>(truth_x(t) / kW), 0.5f}});
    log.add_clock_pair(kOffset, 5'000'000); // offset kOffset - 5 ms, before the device restarts: must go
    log.add_clock_pair(kOffset + 1'000'000, 1'000'000);  // its clock went back: restarted
    log.add_clock_pair(kOffset + 2'300'000, 2'000'000);  // a delayed sample: not the minimum
    for (int i = 0; i < 100; ++i) {
        const int64_t poll = kOffset + 200'000'000 + i * 10'000'000;
        DisplayFrame f;
        f.poll_ns = poll;
        const float newest = static_cast<float>(truth_x(poll - kOffset) / kW);
        f.filtered = f.raw = {newest, 0.5f};
        f.have_pred = true;
        f.pred = pursuit(poll, i % 10 != 0); // every tenth record is not valid
        log.add_frame(f);
    }
    DisplayErrorSettings s;
    s.latencies_ms = {0, 10, 20};
    const auto j = nlohmann::json::parse(log.report(s, 20));
    ASSERT_EQ(j["latencies"].size(), 3u);
    for (const auto& l : j["latencies"]) {
        const double lat = l["latency_ms"];
        const double lag_deg = kSpeedPx * lat * 1e-3 * kDegPerPx; // the newest sample's error
        EXPECT_EQ(l["frames_scored"], 100);
        EXPECT_EQ(l["prediction_fallbacks"], 10);
        EXPECT_NEAR(l["filtered"]["median_deg"].get<double>(), lag_deg, 1e-3) << lat;
        EXPECT_NEAR(l["raw"]["mean_deg"].get<double>(), lag_deg, 1e-3) << lat;
        // Valid predictions are exact; the fallbacks carry the lag: mean = lag / 10.
        EXPECT_NEAR(l["predicted"]["median_deg"].get<double>(), 0.0, 1e-3) << lat;
        EXPECT_NEAR(l["predicted"]["mean_deg"].get<double>(), lag_deg / 10, 1e-3) << lat;
        EXPECT_EQ(l["saccade"]["predicted"]["n"], 0) << "10 deg/s is not a saccade";
    }
}

TEST(DisplayError, NoTruthOrNoPredictionIsAnErrorNotAFigure) {
    DisplayErrorLog log;
    EXPECT_THROW(log.report({}, 20), std::runtime_error); // no device time seen
    log.add_clock_pair(10, 0);
    DisplayFrame f;
    f.poll_ns = 100;
    log.add_frame(f); // no prediction record: the screen size is unknown
    EXPECT_THROW(log.report({}, 20), std::runtime_error);
}

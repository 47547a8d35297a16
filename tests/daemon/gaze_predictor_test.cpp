// Gaze at display time: the predictor against the observer model's noise-free
// truth (error vs horizon, saccade landing), against the no-prediction
// baseline on the same samples; libfovea's evaluator against closed forms;
// invalid input never yields a prediction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "fovea/fovea.h"
#include "gaze_predictor.h"
#include "observer.h"

namespace {

struct ModelRun {
    fovea::ViewGeometry geo;
    std::vector<int64_t> t;
    std::vector<double> x, y, tx, ty; // noisy input px, truth deg
    std::vector<uint8_t> label;
    std::vector<fovea_gaze_prediction> rec;
};

ModelRun run(double seconds, double noise_deg, uint64_t seed) {
    fovea::sim::ObserverParams p;
    p.seed = seed;
    p.pursuit_prob = 0.3;
    fovea::sim::Observer obs(p);
    ModelRun r;
    r.geo = {p.screen.width_px, p.screen.height_px, p.screen.width_m, p.screen.height_m, p.screen.distance_m};
    fovea::GazePredictorParams pp;
    pp.geometry = r.geo;
    fovea::GazePredictor pred(pp);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, noise_deg / p.screen.deg_per_px());
    for (int i = 0; i < int(seconds * 500); ++i) {
        const int64_t t = int64_t(i) * 2'000'000;
        const auto& s = obs.at(t);
        const bool open = s.eye[0].open;
        r.t.push_back(t);
        r.x.push_back(open ? s.eye[0].x_px + n(rng) : NAN);
        r.y.push_back(open ? s.eye[0].y_px + n(rng) : NAN);
        r.tx.push_back(r.geo.x_deg(s.eye[0].x_px));
        r.ty.push_back(r.geo.y_deg(s.eye[0].y_px));
        r.label.push_back(open ? uint8_t(s.label) : 0);
        r.rec.push_back(pred.push(t, r.x.back(), r.y.back(), open, uint64_t(i)));
    }
    return r;
}

double err(const ModelRun& r, double xpx, double ypx, size_t j) {
    return std::hypot(r.geo.x_deg(xpx) - r.tx[j], r.geo.y_deg(ypx) - r.ty[j]);
}

TEST(GazePredictor, BeatsNoPredictionOnTheModel) {
    const ModelRun r = run(60, 0.05, 21);
    for (int h_ms : {10, 20}) {
        const size_t step = size_t(h_ms / 2);
        double ep = 0, eb = 0, pp = 0, pb = 0;
        size_t n = 0, np = 0;
        for (size_t i = 0; i + step < r.t.size(); ++i) {
            if (!std::isfinite(r.x[i]) || !std::isfinite(r.x[i + step])) continue;
            fovea_gaze_estimate g;
            ASSERT_EQ(fovea_predict_gaze(&r.rec[i], r.t[i + step], &g), FOVEA_OK) << "valid input must predict";
            ASSERT_TRUE(g.valid);
            EXPECT_NEAR(g.horizon_ms, h_ms, 1e-3);
            const double a = err(r, g.x_px, g.y_px, i + step), b = err(r, r.x[i], r.y[i], i + step);
            ep += a;
            eb += b;
            ++n;
            if (r.label[i] == uint8_t(fovea::sim::Label::Pursuit) && r.label[i + step] == r.label[i]) {
                pp += a;
                pb += b;
                ++np;
            }
        }
        ASSERT_GT(n, 10000u);
        ASSERT_GT(np, 1000u);
        EXPECT_LT(ep / n, 0.9) << h_ms << " ms: the issue's goal";
        EXPECT_LT(ep / n, 0.9 * eb / n) << h_ms << " ms: prediction must beat the newest sample";
        EXPECT_LT(pp / np, 0.8 * pb / np) << h_ms << " ms in pursuit: extrapolation must help";
        RecordProperty("mean_err_" + std::to_string(h_ms) + "ms", std::to_string(ep / n));
    }
}

TEST(GazePredictor, PredictsSaccadeLandingOnTheModel) {
    const ModelRun r = run(60, 0.05, 22);
    double ep = 0, eb = 0;
    size_t n = 0;
    for (size_t a = 1; a < r.t.size();) {
        if (r.label[a] != uint8_t(fovea::sim::Label::Saccade)) { ++a; continue; }
        size_t b = a;
        while (b < r.t.size() && r.label[b] == r.label[a]) ++b;
        const size_t last = b - 1, k = a + (last - a) * 6 / 10; // 60 % elapsed
        const double amp = std::hypot(r.tx[last] - r.tx[a], r.ty[last] - r.ty[a]);
        if (amp >= 3 && b < r.t.size()) {
            const auto& p = r.rec[k];
            const bool land = (p.valid & FOVEA_PRED_LANDING) && p.phase == FOVEA_PRED_SACCADE;
            ep += err(r, land ? p.landing_x_px : r.x[k], land ? p.landing_y_px : r.y[k], last);
            eb += err(r, r.x[k], r.y[k], last);
            ++n;
        }
        a = b;
    }
    ASSERT_GT(n, 50u);
    EXPECT_LT(ep / n, 0.75 * eb / n) << "landing at 60 % elapsed vs where the eye is then";
    RecordProperty("landing_err_60pct", std::to_string(ep / n));
}

TEST(GazePredictor, InvalidInputIsNeverPredicted) {
    fovea::GazePredictor pred;
    for (int i = 0; i < 100; ++i) pred.push(int64_t(i) * 2'000'000, 960 + i, 540, true);
    const auto bad = pred.push(200'000'000, NAN, 540, true);
    EXPECT_FALSE(bad.valid & FOVEA_PRED_VALID);
    fovea_gaze_estimate g;
    EXPECT_EQ(fovea_predict_gaze(&bad, 210'000'000, &g), FOVEA_ERR_NO_DATA);
    EXPECT_FALSE(g.valid);
    EXPECT_TRUE(std::isnan(g.x_px));
    EXPECT_FALSE(pred.push(202'000'000, 960, 540, false).valid & FOVEA_PRED_VALID);
    // A time gap is signal loss too; the first sample after it is a plain
    // fixation (no velocity carried across the gap).
    const auto after = pred.push(900'000'000, 1000, 540, true);
    EXPECT_TRUE(after.valid & FOVEA_PRED_VALID);
    EXPECT_EQ(after.phase, FOVEA_PRED_FIXATION);
    EXPECT_EQ(after.vx_px_s, 0.0f);
    EXPECT_EQ(fovea_predict_gaze(&after, 910'000'000, &g), FOVEA_OK);
    EXPECT_FLOAT_EQ(g.x_px, 1000.0f);
}

fovea_gaze_prediction record(uint8_t phase) {
    fovea_gaze_prediction p{};
    p.h.type = FOVEA_REC_GAZE_PREDICTION;
    p.h.size = sizeof p;
    p.t0_ns = 1'000'000'000;
    p.saccade_onset_ns = p.landing_ns = FOVEA_TIME_NONE;
    p.x_px = 100;
    p.y_px = 200;
    p.phase = phase;
    p.valid = FOVEA_PRED_VALID;
    p.max_horizon_ms = 100;
    p.confidence = 0.8f;
    p.error0_deg = 0.1f;
    p.error_rate_deg_s = 2;
    p.screen_w_px = 1000;
    p.screen_h_px = 500;
    p.profile_exp = 1;
    return p;
}

TEST(PredictGaze, ClosedForms) {
    fovea_gaze_estimate g;
    auto fix = record(FOVEA_PRED_FIXATION);
    ASSERT_EQ(fovea_predict_gaze(&fix, fix.t0_ns + 20'000'000, &g), FOVEA_OK);
    EXPECT_FLOAT_EQ(g.x_px, 100);
    EXPECT_FLOAT_EQ(g.y_norm, 0.4f);
    EXPECT_FLOAT_EQ(g.confidence, 0.8f * 0.8f); // falls linearly to 0 at max horizon
    EXPECT_FLOAT_EQ(g.error_deg, 0.1f + 2 * 0.02f);
    auto pur = record(FOVEA_PRED_PURSUIT);
    pur.vx_px_s = 500;
    pur.vy_px_s = -250;
    ASSERT_EQ(fovea_predict_gaze(&pur, pur.t0_ns + 10'000'000, &g), FOVEA_OK);
    EXPECT_NEAR(g.x_px, 105, 1e-4);
    EXPECT_NEAR(g.y_px, 197.5, 1e-4);
    // Saccade from (100,200) at onset = t0 to (300,200) in 40 ms: minimum jerk
    // is at half way at half time, at the landing point from landing time on.
    auto sac = record(FOVEA_PRED_SACCADE);
    sac.valid = FOVEA_PRED_VALID | FOVEA_PRED_LANDING;
    sac.saccade_onset_ns = sac.t0_ns;
    sac.landing_ns = sac.t0_ns + 40'000'000;
    sac.onset_x_px = 100;
    sac.onset_y_px = 200;
    sac.landing_x_px = 300;
    sac.landing_y_px = 200;
    ASSERT_EQ(fovea_predict_gaze(&sac, sac.t0_ns + 20'000'000, &g), FOVEA_OK);
    EXPECT_NEAR(g.x_px, 200, 1e-3);
    ASSERT_EQ(fovea_predict_gaze(&sac, sac.t0_ns + 60'000'000, &g), FOVEA_OK);
    EXPECT_NEAR(g.x_px, 300, 1e-3);
    // Mid-flight t0: the rest of the profile covers the rest of the distance.
    sac.t0_ns += 10'000'000;
    sac.x_px = 100 + 200 * float(0.103515625); // minjerk(0.25)
    ASSERT_EQ(fovea_predict_gaze(&sac, sac.saccade_onset_ns + 20'000'000, &g), FOVEA_OK);
    EXPECT_NEAR(g.x_px, 200, 1e-3);
    // Outside the horizon, before t0, another record type: no estimate.
    EXPECT_EQ(fovea_predict_gaze(&fix, fix.t0_ns + 101'000'000, &g), FOVEA_ERR_NO_DATA);
    EXPECT_EQ(fovea_predict_gaze(&fix, fix.t0_ns - 1'000'000, &g), FOVEA_ERR_NO_DATA);
    fix.h.type = FOVEA_REC_EVENT;
    EXPECT_EQ(fovea_predict_gaze(&fix, fix.t0_ns, &g), FOVEA_ERR_ARGUMENT);
    EXPECT_EQ(fovea_predict_gaze(nullptr, 0, &g), FOVEA_ERR_ARGUMENT);
}

} // namespace

// Alternative gaze filters and the GazeFilter stage, checked against known
// truth: constant and ramp inputs, spikes, and noise on the observer model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "filters.h"
#include "gaze_filter.h"

namespace {

using fovea::FilterKind;

TEST(MovingAverage, MeanOfWindowAndReset) {
    fovea::MovingAverage m(4);
    EXPECT_DOUBLE_EQ(m(1, 0), 1);
    EXPECT_DOUBLE_EQ(m(3, 0.002), 2);
    m(5, 0.004);
    EXPECT_DOUBLE_EQ(m(7, 0.006), 4);
    EXPECT_DOUBLE_EQ(m(9, 0.008), 6); // 3,5,7,9
    EXPECT_TRUE(std::isnan(m(NAN, 0.01)));
    EXPECT_DOUBLE_EQ(m(10, 0.012), 10); // restarted
}

TEST(Kalman, TracksRampWithoutSteadyStateError) {
    fovea::KalmanCV<double> k({1000, 0.04, 500, 0.1});
    double y = 0;
    for (int i = 0; i < 2000; ++i) y = k(10.0 * i / 500.0, i / 500.0); // 10 deg/s
    EXPECT_NEAR(y, 10.0 * 1999 / 500.0, 1e-3);
    EXPECT_NEAR(k.velocity(), 10.0, 1e-2);
}

TEST(Kalman, ReducesWhiteNoise) {
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 0.2);
    fovea::KalmanCV<double> k({10, 0.04, 500, 0.1});
    double se = 0;
    for (int i = 0; i < 5000; ++i) {
        double y = k(n(rng), i / 500.0);
        if (i > 500) se += y * y;
    }
    EXPECT_LT(std::sqrt(se / 4499), 0.1); // < half the input SD
}

TEST(Kalman, GapAndBadTimeRecover) {
    fovea::KalmanCV<double> k;
    for (int i = 0; i < 100; ++i) k(1.0, i / 500.0);
    EXPECT_DOUBLE_EQ(k(7.0, 10.0), 7.0); // gap > max_gap: restart at the sample
    EXPECT_TRUE(std::isfinite(k(7.0, 10.0)));  // duplicate time
    EXPECT_TRUE(std::isfinite(k(7.0, 9.0)));   // backward time
    EXPECT_TRUE(std::isnan(k(NAN, 10.1)));
    EXPECT_DOUBLE_EQ(k(2.0, 10.2), 2.0);
}

TEST(Stampe, RemovesOneAndTwoSampleSpikes) {
    fovea::StampeFilter s(2);
    const double in[] = {0, 0, 0, 5, 0, 0, 0, 4, 4, 0, 0, 0, 0};
    double out[13];
    for (int i = 0; i < 13; ++i) out[i] = s(in[i], i * 0.002);
    // Output lags by 2 samples; every spike is gone.
    for (int i = 4; i < 13; ++i) EXPECT_DOUBLE_EQ(out[i], 0) << "i=" << i;
}

TEST(Stampe, KeepsSteps) {
    fovea::StampeFilter s(2);
    double last = 0;
    for (int i = 0; i < 20; ++i) last = s(i < 10 ? 0 : 3, i * 0.002);
    EXPECT_DOUBLE_EQ(last, 3);
}

fovea_gaze_sample sample(double t, float x, float y, bool valid) {
    fovea_gaze_sample g{};
    g.h.type = FOVEA_REC_GAZE;
    g.h.t_host_ns = int64_t(t * 1e9);
    g.h.t_device_ns = FOVEA_TIME_NONE;
    g.h.seq = uint64_t(std::lround(t * 500));
    for (auto& e : g.eye) {
        e.x_px = valid ? x : NAN;
        e.y_px = valid ? y : NAN;
        e.valid = valid ? FOVEA_EYE_GAZE : 0;
    }
    return g;
}

TEST(GazeFilter, EveryKindSmoothsNoiseAndHoldsTheMean) {
    for (FilterKind k : {FilterKind::OneEuro, FilterKind::MovingAverage, FilterKind::Kalman}) {
        fovea::GazeFilterParams p;
        p.kind = k;
        p.kalman.q = 50;
        fovea::GazeFilter f(p);
        std::mt19937 rng(7);
        std::normal_distribution<double> n(0, 8.0); // px
        double se_in = 0, se_out = 0;
        for (int i = 0; i < 3000; ++i) {
            const double dx = n(rng);
            fovea_gaze_sample out;
            f.push(sample(i / 500.0, float(960 + dx), 540, true), out);
            ASSERT_TRUE(out.eye[0].valid & FOVEA_EYE_GAZE);
            EXPECT_EQ(out.source_seq, uint64_t(i));
            if (i > 500) {
                se_in += dx * dx;
                se_out += (out.eye[0].x_px - 960) * (out.eye[0].x_px - 960);
                EXPECT_NEAR(out.eye[1].y_px, 540, 1e-3);
            }
        }
        EXPECT_LT(se_out, 0.5 * se_in) << "kind " << int(k);
    }
}

TEST(GazeFilter, InvalidEyeIsNotPublishedAndRecovers) {
    fovea::GazeFilter f;
    fovea_gaze_sample out;
    for (int i = 0; i < 50; ++i) f.push(sample(i / 500.0, 100, 100, true), out);
    f.push(sample(50 / 500.0, 100, 100, false), out);
    EXPECT_FALSE(out.eye[0].valid & FOVEA_EYE_GAZE);
    f.push(sample(51 / 500.0, 700, 300, true), out);
    EXPECT_NEAR(out.eye[0].x_px, 700, 1e-3); // first sample after loss passes through
    EXPECT_NEAR(out.eye[0].y_px, 300, 1e-3);
}

} // namespace

// Numerical stability (short version of fovea-bench-stability): adversarial
// input to every stage must never publish a non-finite or unbounded valid
// field, filters recover within their documented bounds, float and double
// agree; incremental quaternion updates stay unit length without drift.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "stability_harness.h"

namespace {

TEST(Stability, AdversarialInputViolatesNoInvariant) {
    for (uint64_t seed : {1u, 2u, 3u}) {
        const auto r = fovea::stress::run(150'000, seed);
        EXPECT_GE(r.inputs, 150'000u);
        EXPECT_EQ(r.violations, 0u) << "seed " << seed << ": " << (r.examples.empty() ? "" : r.examples[0]);
    }
}

TEST(Stability, QuaternionUpdatesDoNotDrift) {
    double ne, ae;
    fovea::stress::quaternion_drift<double>(2'000'000, ne, ae);
    EXPECT_LT(ne, 1e-12);
    EXPECT_LT(ae, 1e-6); // degrees after 200 rad of accumulated rotation
    fovea::stress::quaternion_drift<float>(2'000'000, ne, ae);
    EXPECT_LT(ne, 1e-6);
    EXPECT_LT(ae, 1.0); // float accumulates rounding: stated tolerance in docs/accuracy.md
}

TEST(Stability, FloatAndDoubleKalmanAgree) {
    fovea::KalmanCV<double> d({1000, 0.04, 500, 0.1});
    fovea::KalmanCV<float> f({1000, 0.04, 500, 0.1});
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
        const double t = i / 500.0, x = 10 * std::sin(t) + (i % 500 == 0 ? 5 : 0);
        worst = std::max(worst, std::fabs(double(f(float(x), float(t))) - d(x, t)));
    }
    EXPECT_LT(worst, 1e-3); // deg; float time over 40 s keeps ~4 us resolution
}

} // namespace

namespace {

// Replaying the same input through a fresh instance gives bit-identical records.
TEST(Stability, ReplayIsBitIdenticalForEveryStage) {
    auto run = [](std::vector<fovea_gaze_sample>& filt, std::vector<fovea_gaze3d>& g3, std::vector<fovea_metrics>& met) {
        fovea::stress::Adversary adv(77);
        fovea::GazeFilter gf;
        fovea::Vergence3D v;
        fovea::Metrics m;
        int64_t t = 0;
        for (int i = 0; i < 20000; ++i) {
            t += adv.step_ns(2'000'000);
            fovea_gaze_sample g{};
            g.h.t_host_ns = t;
            g.h.t_device_ns = FOVEA_TIME_NONE;
            g.h.seq = uint64_t(i);
            for (auto& e : g.eye) {
                e.x_px = float(960 + adv.value(300));
                e.y_px = float(540 + adv.value(200));
                e.valid = adv.pick(10) ? FOVEA_EYE_GAZE : 0;
            }
            fovea_gaze_sample o{}; // compared with memcmp below: no uninitialised bytes
            gf.push(g, o);
            filt.push_back(o);
            fovea_gaze3d o3{};
            if (v.push(g, nullptr, o3)) g3.push_back(o3);
            fovea_event e{};
            e.phase = FOVEA_PHASE_OFFSET;
            e.event_type = uint16_t(1 + i % 2);
            e.offset_ns = t;
            e.duration_ms = float(100 + i % 300);
            e.amplitude_deg = float(1 + i % 7);
            m.on_event(e);
            m.on_gaze(t, adv.value(10), adv.value(10), true, 3.5 + 0.01 * (i % 17), true);
            fovea_metrics mo{};
            if (m.poll(t, mo)) met.push_back(mo);
        }
    };
    std::vector<fovea_gaze_sample> fa, fb;
    std::vector<fovea_gaze3d> ga, gb;
    std::vector<fovea_metrics> ma, mb;
    run(fa, ga, ma);
    run(fb, gb, mb);
    ASSERT_EQ(fa.size(), fb.size());
    ASSERT_EQ(ga.size(), gb.size());
    ASSERT_EQ(ma.size(), mb.size());
    ASSERT_GT(ga.size(), 1000u);
    ASSERT_GT(ma.size(), 10u);
    EXPECT_EQ(0, std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(fa[0])));
    EXPECT_EQ(0, std::memcmp(ga.data(), gb.data(), ga.size() * sizeof(ga[0])));
    EXPECT_EQ(0, std::memcmp(ma.data(), mb.data(), ma.size() * sizeof(ma[0])));
}

} // namespace

// Numerical stability (short version of fovea-bench-stability): adversarial
// input to every stage must never publish a non-finite or unbounded valid
// field, filters recover within their documented bounds, float and double
// agree; incremental quaternion updates stay unit length without drift.
#include <gtest/gtest.h>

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

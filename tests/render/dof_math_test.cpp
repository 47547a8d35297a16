// Equation 1/2 of seed 000 and the focus filter against closed-form truth.
#include "dof_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fovea::render;

TEST(Coc, Equation1MatchesHammonForm) {
    // Hammon Eq. 1: c = a*f*|u - uo| / (u*(uo - f)), the same expression.
    const double a = 0.02, f = 0.05, d0 = 3.0;
    for (double dp : {0.5, 1.0, 2.9, 3.0, 7.0, 100.0}) {
        const double hammon = a * f * std::abs(dp - d0) / (dp * (d0 - f));
        EXPECT_NEAR(coc_sensor(a, f, d0, dp), hammon, 1e-12) << dp;
    }
    EXPECT_EQ(coc_sensor(a, f, d0, d0), 0.0);
}

TEST(Coc, FarFieldBoundedNearFieldGrows) {
    const double a = 0.02, f = 0.05, d0 = 3.0;
    EXPECT_NEAR(coc_sensor(a, f, d0, 1e9), a * f / (d0 - f), 1e-9); // Hammon: far CoC -> a*f/(d0-f)
    EXPECT_GT(coc_sensor(a, f, d0, 0.2), 10 * coc_sensor(a, f, d0, 30.0));
}

TEST(Coc, GuardsAtFocusEqualsFocalLengthAndZeroDepth) {
    const double a = 0.02, f = 0.05;
    const double c1 = coc_sensor(a, f, f, 1.0), c2 = coc_sensor(a, f, 0.0, 1.0);
    EXPECT_TRUE(std::isfinite(c1));
    EXPECT_TRUE(std::isfinite(c2));
    EXPECT_TRUE(std::isfinite(coc_sensor(a, f, 2.0, 0.0)));
    EXPECT_TRUE(std::isfinite(coc_pixels(Lens{}, 0.0, 0.0, 0.45, 720)));
}

TEST(Coc, PixelsEqualAccumulationGeometry) {
    // A point at dp seen through a lens of radius a/2 focused at d0 smears over
    // a disk of diameter a*|dp-d0|/dp on the focal plane; in pixels that is
    // divided by the focal plane's pixel size 2*d0*tan(fovy/2)/H.
    Lens lens;
    lens.aperture_m = 0.036;
    lens.focal_m = 0.05;
    const double fovy = 0.4538, d0 = 4.0;
    const int H = 720;
    for (double dp : {1.0, 2.0, 8.0, 50.0}) {
        const double world = lens.aperture_m * std::abs(dp - d0) / dp;
        const double px = world / (2 * d0 * std::tan(fovy / 2) / H);
        EXPECT_NEAR(coc_pixels(lens, d0, dp, fovy, H), px, 1e-9 * px) << dp;
        EXPECT_NEAR(coc_pixel_scale(lens, d0, fovy, H) * std::abs(1 - d0 / dp), px, 1e-9 * px);
    }
}

TEST(Coc, Equation2ExtrapolatesPastTheSilhouette) {
    // Edge between D0 (outside, in focus) and D1 (near object): the blur gives
    // (D0+D1)/2 at the edge; Eq. 2 recovers D1 outside and keeps D1 inside.
    const double d1 = 8.0;
    EXPECT_DOUBLE_EQ(extrapolate_near_coc(0.0, d1 / 2), d1);
    EXPECT_DOUBLE_EQ(extrapolate_near_coc(d1, d1 / 2), d1);
    EXPECT_DOUBLE_EQ(extrapolate_near_coc(0.0, 0.0), 0.0);
}

TEST(Focus, AdaptsInDioptersWithTimeConstant) {
    FocusFilter f(0.2);
    EXPECT_DOUBLE_EQ(f.update(1.0, 0.0, false), 1.0); // first sample initialises
    // Step to 4 m (0.25 D): after one tau, 63.2 % of the diopter step is done.
    double d = 0;
    for (int i = 0; i < 20; ++i) d = f.update(4.0, 0.01, false);
    const double expected_D = 1.0 + (0.25 - 1.0) * (1 - std::exp(-1.0));
    EXPECT_NEAR(1.0 / d, expected_D, 1e-9);
}

TEST(Focus, FrozenDuringSaccade) {
    FocusFilter f(0.1);
    f.update(2.0, 0.0, false);
    for (int i = 0; i < 50; ++i) EXPECT_DOUBLE_EQ(f.update(10.0, 0.01, true), 2.0);
    EXPECT_GT(f.update(10.0, 0.5, false), 2.0);
}

TEST(Focus, MedianIgnoresOutliers) {
    std::vector<float> d(101, 3.0f);
    for (int i = 0; i < 40; ++i) d[i] = (i % 2) ? 0.5f : 100.0f; // edge pixels on both sides
    EXPECT_FLOAT_EQ(static_cast<float>(robust_focus_depth(d.data(), static_cast<int>(d.size()), 9.0)), 3.0f);
    EXPECT_DOUBLE_EQ(robust_focus_depth(d.data(), 0, 9.0), 9.0);
}

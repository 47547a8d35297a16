// FLIP and SSIM against known properties.
#include "metrics.h"
#include "png_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace fovea::render;

namespace {

Image pattern(int w, int h) {
    Image im(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = im.at(x, y);
            p[0] = 0.5f + 0.4f * std::sin(x * 0.4f);
            p[1] = ((x / 8 + y / 8) % 2) ? 0.8f : 0.2f;
            p[2] = static_cast<float>(y) / h;
        }
    return im;
}

Image box_blur(const Image& in, int r) {
    Image out(in.width, in.height);
    for (int y = 0; y < in.height; ++y)
        for (int x = 0; x < in.width; ++x)
            for (int c = 0; c < 3; ++c) {
                float s = 0;
                int n = 0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        const int xx = std::clamp(x + dx, 0, in.width - 1), yy = std::clamp(y + dy, 0, in.height - 1);
                        s += in.at(xx, yy)[c];
                        ++n;
                    }
                out.at(x, y)[c] = s / n;
            }
    return out;
}

double mean_flip(const Image& a, const Image& b) {
    return masked_mean(flip_map(a, b, 20.0), a.width, a.height, Disk{});
}

} // namespace

TEST(Metrics, IdenticalImagesGiveZeroFlipAndUnitSsim) {
    const Image a = pattern(64, 48);
    EXPECT_DOUBLE_EQ(mean_flip(a, a), 0.0);
    EXPECT_NEAR(masked_mean(ssim_map(a, a), 64, 48, Disk{}), 1.0, 1e-6);
}

TEST(Metrics, BlackVersusWhiteIsNearMaximal) {
    Image black(32, 32), white(32, 32);
    for (auto& v : white.rgb) v = 1.0f;
    EXPECT_GT(mean_flip(black, white), 0.9);
    EXPECT_LT(masked_mean(ssim_map(black, white), 32, 32, Disk{}), 0.01);
}

TEST(Metrics, MoreBlurMeansMoreError) {
    const Image a = pattern(96, 64);
    const Image b1 = box_blur(a, 1), b3 = box_blur(a, 3);
    EXPECT_GT(mean_flip(a, b1), 0.0);
    EXPECT_GT(mean_flip(a, b3), mean_flip(a, b1));
    const double s1 = masked_mean(ssim_map(a, b1), 96, 64, Disk{}), s3 = masked_mean(ssim_map(a, b3), 96, 64, Disk{});
    EXPECT_LT(s1, 1.0);
    EXPECT_LT(s3, s1);
}

TEST(Metrics, FoveaDiskSelectsOnlyTheDifferingRegion) {
    Image a = pattern(80, 80), b = a;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x) b.at(x, y)[0] = 1.0f - a.at(x, y)[0];
    const ErrorReport inside = compare_images(a, b, 20.0, Disk{10, 10, 8});
    const ErrorReport outside = compare_images(a, b, 20.0, Disk{60, 60, 8});
    EXPECT_GT(inside.fovea.flip, 0.1);
    EXPECT_NEAR(outside.fovea.flip, 0.0, 1e-6);
    EXPECT_GT(inside.frame.flip, outside.fovea.flip);
}

TEST(Metrics, SizeMismatchIsAnError) {
    EXPECT_THROW(flip_map(Image(4, 4), Image(5, 4), 20), std::invalid_argument);
    EXPECT_THROW(ssim_map(Image(4, 4), Image(4, 5)), std::invalid_argument);
}

TEST(Metrics, FlipMatchesNvidiaReferenceImplementation) {
    // Golden vector: NVIDIA's flip-evaluator 1.7 (PyPI), evaluate(a, b, "LDR",
    // {"ppd": p}) on these two fixed PNGs (a room frame with DoF and without;
    // never regenerated) gave these means (2026-12-15).
    const std::string dir = std::string(FOVEA_SOURCE_DIR) + "/tests/render/golden/";
    const Image ref = read_png(dir + "flip_vector_a.png"), test = read_png(dir + "flip_vector_b.png");
    EXPECT_NEAR(masked_mean(flip_map(ref, test, 6.8), ref.width, ref.height, Disk{}), 0.0575663261115551, 2e-5);
    EXPECT_NEAR(masked_mean(flip_map(ref, test, 67.02), ref.width, ref.height, Disk{}), 0.03264782950282097, 2e-5);
}

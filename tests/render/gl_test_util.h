// Helpers shared by the GL tests: one headless context per process.
#pragma once

#include "gl_context.h"
#include "image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace fovea::render::test {

inline GlContext& context() {
    static std::unique_ptr<GlContext> ctx = make_headless_context();
    return *ctx;
}

// Mean absolute Laplacian of luma within a disk: a local sharpness measure.
inline double sharpness(const Image& im, double cx, double cy, double r) {
    auto luma = [&](int x, int y) {
        const float* p = im.at(x, y);
        return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    };
    double s = 0;
    int n = 0;
    for (int y = 1; y < im.height - 1; ++y)
        for (int x = 1; x < im.width - 1; ++x) {
            if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) > r * r) continue;
            s += std::abs(4 * luma(x, y) - luma(x - 1, y) - luma(x + 1, y) - luma(x, y - 1) - luma(x, y + 1));
            ++n;
        }
    return n ? s / n : 0.0;
}

} // namespace fovea::render::test

// Image-quality metrics for golden tests and the DoF benchmark.
//
// SSIM: Wang, Bovik, Sheikh & Simoncelli 2004 on Rec.709 luma of the
//   display values, 11x11 Gaussian window (sigma 1.5), K1 0.01, K2 0.03,
//   dynamic range 1, borders clamped. Identical images give 1 everywhere.
// FLIP: LDR-FLIP (Andersson et al. 2020, NVIDIA) re-implemented from the
//   paper's description: YCxCz opponent space, CSF pre-filter, Hunt-adjusted
//   HyAB colour difference, edge/point feature difference, combined as
//   dE_c^(1-dE_f). Range [0,1]; identical images give 0 everywhere. Matches
//   NVIDIA's flip-evaluator 1.7 to ~1e-5 in the mean (tests/render/metrics_test.cpp).
//   `ppd` = pixels per degree of the viewing geometry.
#pragma once

#include "image.h"

#include <vector>

namespace fovea::render {

std::vector<float> ssim_map(const Image& a, const Image& b);
std::vector<float> flip_map(const Image& reference, const Image& test, double ppd);

struct ErrorStats {
    double flip = 0;      // mean FLIP
    double one_minus_ssim = 0;
};

// Whole-frame and disk statistics of both metrics.
struct ErrorReport {
    ErrorStats frame, fovea;
};
ErrorReport compare_images(const Image& reference, const Image& test, double ppd, const Disk& fovea);

} // namespace fovea::render

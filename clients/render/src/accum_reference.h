// Ground-truth depth of field: an accumulation-buffer render (Haeberli &
// Akeley 1990). S pinhole renders with the eye on the lens disk (radius a/2,
// progressive Halton samples), frusta sheared to share the focal plane at d0,
// averaged in RGBA32F. S doubles until the mean FLIP between the S- and
// 2S-sample images drops below `threshold` (or S reaches max_samples).
#pragma once

#include "camera.h"
#include "dof_math.h"
#include "image.h"
#include "scene.h"

namespace fovea::render {

struct AccumOptions {
    int start_samples = 16;
    int max_samples = 512;
    double threshold_flip = 0.005;
    double ppd = 20.0; // viewing geometry for the convergence FLIP
};

struct AccumResult {
    Image image;
    int samples = 0;
    bool converged = false;
    double last_delta_flip = 0; // FLIP(S/2, S) at the end
    double ms = 0;             // total GPU+CPU time including convergence checks
};

AccumResult accumulate_reference(Scene& scene, const Camera& cam, const Lens& lens, double focus_m,
                                 int width, int height, const AccumOptions& opt);

} // namespace fovea::render

// Model of a video eye tracker's raw measure: the pupil-centre to corneal-
// reflection (pupil-CR) vector in camera pixels, as a function of the eye's
// rotation. The vector grows with the sine of the rotation (the pupil moves
// on a sphere of radius ~ the corneal curvature centre distance), with a
// per-eye gain, offset and small cross-coupling from the camera's off-axis
// view. A 2nd-order polynomial maps it back to the screen well but not
// exactly, as with real trackers; emulators fill fovea_eye.raw[] from it.
#pragma once

#include <cmath>

namespace fovea::sim {

struct RawMeasureModel {
    double gain_px[2] = {52.0, 49.0};     // camera px of P-CR per radian-ish, per eye
    double offset_px[2][2] = {{3.0, -2.0}, {-1.5, 2.5}};
    double cross = 0.08;                  // x-y coupling (camera off-axis)
    double vertical_gain = 0.92;          // vertical pupil motion is foreshortened
    double quad = 0.05;                   // vertical offset growing with horizontal angle^2

    void raw(int eye, double x_deg, double y_deg, double& rx, double& ry) const {
        constexpr double kRad = 3.14159265358979323846 / 180.0;
        const double sh = std::sin(x_deg * kRad), sv = std::sin(y_deg * kRad);
        const double g = gain_px[eye & 1];
        rx = g * (sh * std::cos(y_deg * kRad) + cross * sh * sv) + offset_px[eye & 1][0];
        ry = g * (vertical_gain * sv + quad * sh * sh) + offset_px[eye & 1][1];
    }
};

} // namespace fovea::sim

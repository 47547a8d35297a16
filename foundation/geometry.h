// Viewing geometry: converts screen pixels to degrees of visual angle. The one
// definition in the tree, shared by adaptors, stages, emulators and the daemon;
// the configuration calls it the screen.
#pragma once

#include <cmath>

namespace fovea {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct ViewGeometry {
    double width_px = 1920, height_px = 1080;
    double width_m = 0.53, height_m = 0.30;
    double distance_m = 0.65; // eye to screen centre

    // Visual angle of a pixel from the screen centre (x right, y down). Uses
    // atan, not a constant px-per-degree, so it stays right near the edges.
    double x_deg(double px) const { return std::atan((px - width_px / 2) * width_m / width_px / distance_m) / kDeg; }
    double y_deg(double py) const { return std::atan((py - height_px / 2) * height_m / height_px / distance_m) / kDeg; }
    double x_px(double deg) const { return width_px / 2 + std::tan(deg * kDeg) * distance_m * width_px / width_m; }
    double y_px(double deg) const { return height_px / 2 + std::tan(deg * kDeg) * distance_m * height_px / height_m; }
    // Degrees per pixel at the centre (REMoDNaV's px2deg).
    double deg_per_px() const { return std::atan2(0.5 * width_m, distance_m) / kDeg / (0.5 * width_px); }
};

using Screen = ViewGeometry;

} // namespace fovea

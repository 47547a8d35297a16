// Screen geometry shared by adaptors, the daemon and the emulators: converts
// between pixels, normalized screen units and degrees of visual angle.
#pragma once

#include <cmath>

namespace fovea {

struct Screen {
    double width_px = 1920, height_px = 1080;
    double width_m = 0.53, height_m = 0.30; // physical size of the active area
    double distance_m = 0.65;               // eye to screen centre

    double px_per_m_x() const { return width_px / width_m; }
    double px_per_m_y() const { return height_px / height_m; }

    // Degrees from the screen centre (x right, y down) to pixels.
    double deg_to_px_x(double deg) const {
        return width_px / 2 + std::tan(deg * kRad) * distance_m * px_per_m_x();
    }
    double deg_to_px_y(double deg) const {
        return height_px / 2 + std::tan(deg * kRad) * distance_m * px_per_m_y();
    }
    double px_to_deg_x(double px) const {
        return std::atan((px - width_px / 2) / px_per_m_x() / distance_m) / kRad;
    }
    double px_to_deg_y(double py) const {
        return std::atan((py - height_px / 2) / px_per_m_y() / distance_m) / kRad;
    }
    // Pixels per degree near the centre (for thresholds given in degrees).
    double px_per_deg() const {
        return std::tan(kRad) * distance_m * px_per_m_x();
    }

    static constexpr double kRad = 3.14159265358979323846 / 180.0;
};

} // namespace fovea

// Ground-truth head motion for head-tracker emulators: smooth yaw/pitch/roll
// oscillations and a small positional sway around a seated pose, in the
// Flock's transmitter frame (x forward, y right, z down; inches, degrees).
#pragma once

#include <cstdint>

namespace fovea::sim {

struct HeadParams {
    double base_in[3] = {12.0, 0.0, 6.0};
    double sway_in = 1.0;
    double yaw_deg = 20, pitch_deg = 10, roll_deg = 5;
    double freq_hz = 0.2;
};

struct HeadTruth {
    double pos_in[3];
    double azimuth_deg, elevation_deg, roll_deg;
    double q[4];       // w, x, y, z (Z-Y-X rotation azimuth, elevation, roll)
    double m[3][3];    // rotation matrix, row-major
};

// Deterministic in t; bird > 1 gets a fixed offset (a hand sensor, say).
HeadTruth head_at(const HeadParams& p, int64_t t_ns, int bird = 1);

} // namespace fovea::sim

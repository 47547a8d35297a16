// Binocular 3D gaze: vergence point from two eyes' screen gaze, and the
// world-space point of regard from the head pose.
//
// Stage Vergence3D:
//   input : fovea_gaze_sample with both eyes' x_px/y_px valid (FOVEA_EYE_GAZE);
//           eye[e].pos_mm (FOVEA_EYE_POSITION) when the tracker gives eye
//           positions, else the eyes sit at -+ipd/2 on the head x axis;
//           optionally the latest fovea_head_pose (nullptr = none).
//   output: fovea_gaze3d (caller sets h.seq, h.device_id): per-eye rays,
//           vergence point, miss distance, depth, vergence angle, quality,
//           method; flags VALID, DEPTH_FLAGGED (near-parallel or diverging
//           rays: cyclopean ray at max_depth), WORLD (point_world set),
//           MONOCULAR (one eye: cyclopean ray of that eye, depth flagged).
//           Returns false (nothing to publish) when no eye is valid.
// Head frame (protocol): metres, x right, y up, -z forward, origin between
// the eyes. The screen (or HMD image plane) the gaze is calibrated on is a
// plane at z = -geometry.distance_m, centred on the axis.
//
// Methods: SCREEN_DISPARITY (seed 001 eq. 1), RAY_MIDPOINT (closest approach
// of the raw rays), and the default FILTERED: each eye's ray is turned into
// angles, the cyclopean direction and the vergence angle are low-passed in
// angle space (1€; averaging angles, not 3D points, which would bias the
// depth toward the observer), and the filtered rays are intersected. All
// are guarded: no non-finite or unbounded value is ever published.
#pragma once

#include <cstdint>

#include "fovea_protocol.h"
#include "foundation/geometry.h"
#include "one_euro.h"
#include "foundation/vec.h"

namespace fovea {

template <class T>
struct RayHit {
    V3<T> point{};
    T miss = 0, depth = 0, vergence_deg = 0;
    bool flagged = false; // near-parallel/diverging/too far: cyclopean ray at the clamp depth
};

struct DepthLimits {
    double min_depth_m = 0.05, max_depth_m = 10.0;
    double parallel_eps = 1e-10; // |d1 x d2|^2 below this (unit rays): parallel
    double max_origin_m = 2.0;   // ray origins (eyes) farther than this from the head origin are garbage
};

// Closest approach of rays o1 + s d1, o2 + t d2 (d normalised inside).
template <class T>
RayHit<T> ray_midpoint(V3<T> o1, V3<T> d1, V3<T> o2, V3<T> d2, const DepthLimits& lim);

// Seed 001 eq. 1: left/right screen gaze (m, from the screen centre, x right,
// y up) on a plane at distance f, eyes b apart: s = b/(x_l - x_r + b),
// point = (s(x_l+x_r)/2, s(y_l+y_r)/2, -s f) in the head frame.
template <class T>
RayHit<T> screen_disparity(T xl, T yl, T xr, T yr, T b, T f, const DepthLimits& lim);

enum class VergenceMethod { ScreenDisparity, RayMidpoint, Filtered };

struct VergenceParams {
    VergenceMethod method = VergenceMethod::Filtered;
    ViewGeometry geometry{};
    double ipd_m = 0.063;
    bool use_eye_positions = true;
    DepthLimits limits{};
    // Temporal filter of the Filtered method, in degrees of angle.
    OneEuroParams direction_filter{0.5, 0.5, 1.0, 500.0};
    OneEuroParams vergence_filter{0.1, 0.02, 1.0, 500.0};
    // Tracker frame -> head frame (eye positions from the tracker).
    double tracker_offset_m[3] = {0, 0, 0};
    double tracker_rotation[4] = {1, 0, 0, 0};
    // Head frame (between the eyes) in the head sensor's frame: the pose of
    // the sensor (e.g. Flock of Birds receiver on the HMD) gives the world.
    double eyes_in_sensor_m[3] = {0, 0, 0};
    double eyes_in_sensor_rotation[4] = {1, 0, 0, 0};
};

class Vergence3D {
public:
    explicit Vergence3D(const VergenceParams& p = {});
    bool push(const fovea_gaze_sample& g, const fovea_head_pose* pose, fovea_gaze3d& out);
    void reset();
    const VergenceParams& params() const { return p_; }

private:
    V3<double> screen_point(double x_px, double y_px) const;
    RayHit<double> filtered(const V3<double> o[2], const V3<double> d[2], double t_s);
    bool to_world(const fovea_head_pose& pose, const V3<double>& p, V3<double>& w) const;

    VergenceParams p_;
    Quat<double> tracker_q_ = identity<double>(), sensor_q_ = identity<double>();
    OneEuro yaw_, pitch_, verg_;
};

} // namespace fovea

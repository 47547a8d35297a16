#include "vergence.h"

#include <algorithm>
#include <cmath>

namespace fovea {

namespace {

template <class T>
RayHit<T> cyclopean_fallback(V3<T> oc, V3<T> dc, T miss, T verg_deg, const DepthLimits& lim) {
    RayHit<T> h;
    h.flagged = true;
    h.depth = T(lim.max_depth_m);
    h.point = oc + dc * h.depth;
    h.miss = std::isfinite(miss) ? std::min(miss, T(1e3)) : T(0);
    h.vergence_deg = std::isfinite(verg_deg) ? verg_deg : T(0);
    return h;
}

template <class T>
V3<T> angles_to_dir(T yaw_deg, T pitch_deg) {
    const T y = yaw_deg * T(kDeg), p = pitch_deg * T(kDeg);
    return {std::cos(p) * std::sin(y), std::sin(p), -std::cos(p) * std::cos(y)};
}

} // namespace

template <class T>
RayHit<T> ray_midpoint(V3<T> o1, V3<T> d1, V3<T> o2, V3<T> d2, const DepthLimits& lim) {
    bool ok1, ok2, okc;
    d1 = normalized(d1, &ok1);
    d2 = normalized(d2, &ok2);
    const V3<T> oc = (o1 + o2) * T(0.5);
    const V3<T> dc = normalized(d1 + d2, &okc);
    const T om = T(lim.max_origin_m);
    const bool origins_ok = all_finite(o1) && all_finite(o2) && std::fabs(o1.x) <= om && std::fabs(o1.y) <= om &&
                            std::fabs(o1.z) <= om && std::fabs(o2.x) <= om && std::fabs(o2.y) <= om && std::fabs(o2.z) <= om;
    if (!ok1 || !ok2 || !okc || !origins_ok) return cyclopean_fallback<T>(origins_ok ? oc : V3<T>{}, dc, T(0), T(0), lim);
    const V3<T> w0 = o1 - o2;
    const T b = glm::dot(d1, d2), d = glm::dot(d1, w0), e = glm::dot(d2, w0);
    const T den = T(1) - b * b; // |d1 x d2|^2 for unit rays
    const T verg = std::acos(std::clamp(b, T(-1), T(1))) / T(kDeg);
    if (!(den > T(lim.parallel_eps))) { // parallel: distance between the lines is the miss
        const V3<T> perp = w0 - d1 * glm::dot(w0, d1);
        return cyclopean_fallback<T>(oc, dc, glm::length(perp), verg, lim);
    }
    const T s = (b * e - d) / den, t = (e - b * d) / den;
    const V3<T> p1 = o1 + d1 * s, p2 = o2 + d2 * t;
    const T miss = glm::length(p1 - p2);
    if (!(s > 0 && t > 0)) return cyclopean_fallback<T>(oc, dc, miss, verg, lim); // diverging
    RayHit<T> h;
    h.point = (p1 + p2) * T(0.5);
    h.miss = miss;
    h.depth = glm::length(h.point - oc);
    h.vergence_deg = verg;
    if (!all_finite(h.point) || !(h.depth <= T(lim.max_depth_m))) return cyclopean_fallback<T>(oc, dc, miss, verg, lim);
    if (h.depth < T(lim.min_depth_m)) { // crossing behind the nose bridge: clamp, flag
        h.depth = T(lim.min_depth_m);
        h.point = oc + dc * h.depth;
        h.flagged = true;
    }
    return h;
}

template <class T>
RayHit<T> screen_disparity(T xl, T yl, T xr, T yr, T b, T f, const DepthLimits& lim) {
    const T xc = (xl + xr) / 2, yc = (yl + yr) / 2;
    bool ok;
    const V3<T> dc = normalized(V3<T>{xc, yc, -f}, &ok);
    const T den = xl - xr + b;
    const T verg = T(2) * std::atan2(den / 2, f) / T(kDeg); // symmetric approximation
    // s = Z/f; Z <= max_depth <=> den >= b f / max_depth. Zero/negative b or
    // den (parallel, diverging) and non-finite input all land here.
    if (!ok || !(b > 0) || !(f > 0) || !(den >= b * f / T(lim.max_depth_m)) || !std::isfinite(den))
        return cyclopean_fallback<T>(V3<T>{}, dc, T(0), std::isfinite(verg) ? verg : T(0), lim);
    const T s = b / den;
    RayHit<T> h;
    h.point = {s * xc, s * yc, -s * f};
    h.depth = glm::length(h.point);
    h.vergence_deg = verg;
    // Eccentric gaze (huge y, or x far off screen) can put the point beyond
    // the clamp even when the disparity is fine: flag and clamp that too.
    if (!all_finite(h.point) || !(h.depth <= T(lim.max_depth_m))) return cyclopean_fallback<T>(V3<T>{}, dc, T(0), verg, lim);
    if (h.depth < T(lim.min_depth_m)) {
        h.depth = T(lim.min_depth_m);
        h.point = dc * h.depth;
        h.flagged = true;
    }
    return h;
}

template RayHit<float> ray_midpoint(V3<float>, V3<float>, V3<float>, V3<float>, const DepthLimits&);
template RayHit<double> ray_midpoint(V3<double>, V3<double>, V3<double>, V3<double>, const DepthLimits&);
template RayHit<float> screen_disparity(float, float, float, float, float, float, const DepthLimits&);
template RayHit<double> screen_disparity(double, double, double, double, double, double, const DepthLimits&);

Vergence3D::Vergence3D(const VergenceParams& p)
    : p_(p), yaw_(p.direction_filter), pitch_(p.direction_filter), verg_(p.vergence_filter) {
    tracker_q_ = normalized(Quat<double>{p.tracker_rotation[0], p.tracker_rotation[1], p.tracker_rotation[2], p.tracker_rotation[3]});
    sensor_q_ = normalized(Quat<double>{p.eyes_in_sensor_rotation[0], p.eyes_in_sensor_rotation[1], p.eyes_in_sensor_rotation[2],
                             p.eyes_in_sensor_rotation[3]});
}

void Vergence3D::reset() {
    yaw_.reset();
    pitch_.reset();
    verg_.reset();
}

V3<double> Vergence3D::screen_point(double x_px, double y_px) const {
    const ViewGeometry& g = p_.geometry;
    return {(x_px - g.width_px / 2) * g.width_m / g.width_px, -(y_px - g.height_px / 2) * g.height_m / g.height_px,
            -g.distance_m};
}

RayHit<double> Vergence3D::filtered(const V3<double> o[2], const V3<double> d[2], double t) {
    double yaw[2], pitch[2];
    for (int e = 0; e < 2; ++e) {
        yaw[e] = std::atan2(d[e].x, -d[e].z) / kDeg;
        pitch[e] = std::asin(std::clamp(d[e].y, -1.0, 1.0)) / kDeg;
    }
    // Average and filter in angle space: cyclopean direction and vergence.
    const double cy = yaw_((yaw[0] + yaw[1]) / 2, t);
    const double cp = pitch_((pitch[0] + pitch[1]) / 2, t);
    const double v = verg_(yaw[0] - yaw[1], t);
    return ray_midpoint(o[0], angles_to_dir(cy + v / 2, cp), o[1], angles_to_dir(cy - v / 2, cp), p_.limits);
}

bool Vergence3D::to_world(const fovea_head_pose& pose, const V3<double>& p, V3<double>& w) const {
    if ((pose.h.flags & (FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION)) != (FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION))
        return false;
    bool ok;
    const Quat<double> q =
        normalized(Quat<double>{pose.orientation[0], pose.orientation[1], pose.orientation[2], pose.orientation[3]}, &ok);
    const V3<double> t{pose.position_m[0], pose.position_m[1], pose.position_m[2]};
    if (!ok || !all_finite(t)) return false;
    const V3<double> in_sensor =
        rotate(sensor_q_, p) + V3<double>{p_.eyes_in_sensor_m[0], p_.eyes_in_sensor_m[1], p_.eyes_in_sensor_m[2]};
    w = rotate(q, in_sensor) + t;
    return all_finite(w) && std::fabs(w.x) < 1e6 && std::fabs(w.y) < 1e6 && std::fabs(w.z) < 1e6;
}

bool Vergence3D::push(const fovea_gaze_sample& g, const fovea_head_pose* pose, fovea_gaze3d& out) {
    out = fovea_gaze3d{};
    out.h.type = FOVEA_REC_GAZE_3D;
    out.h.size = sizeof(fovea_gaze3d);
    out.h.t_host_ns = g.h.t_host_ns;
    out.h.t_device_ns = g.h.t_device_ns;
    out.source_seq = g.h.seq;
    const double t = double(g.h.t_device_ns != FOVEA_TIME_NONE ? g.h.t_device_ns : g.h.t_host_ns) * 1e-9;

    bool valid[2];
    V3<double> o[2]{}, d[2]{};
    for (int e = 0; e < 2; ++e) {
        const fovea_eye& ey = g.eye[e];
        valid[e] = (ey.valid & FOVEA_EYE_GAZE) && std::isfinite(ey.x_px) && std::isfinite(ey.y_px) &&
                   std::fabs(ey.x_px) < 1e6f && std::fabs(ey.y_px) < 1e6f;
        o[e] = {(e == 0 ? -0.5 : 0.5) * p_.ipd_m, 0, 0};
        if (p_.use_eye_positions && (ey.valid & FOVEA_EYE_POSITION)) {
            const V3<double> pt{ey.pos_mm[0] * 1e-3, ey.pos_mm[1] * 1e-3, ey.pos_mm[2] * 1e-3};
            const V3<double> ph = rotate(tracker_q_, pt) +
                                  V3<double>{p_.tracker_offset_m[0], p_.tracker_offset_m[1], p_.tracker_offset_m[2]};
            if (all_finite(ph) && glm::length(ph) < 1.0) o[e] = ph; // an eye a metre from the head is a bad record
        }
        bool ok = false;
        if (valid[e]) d[e] = normalized(screen_point(ey.x_px, ey.y_px) - o[e], &ok);
        valid[e] = valid[e] && ok;
    }
    if (!valid[0] && !valid[1]) {
        reset(); // a gap: the filtered state says nothing about the next fixation
        return false;
    }
    RayHit<double> h;
    uint16_t flags = FOVEA_G3D_VALID;
    if (valid[0] != valid[1]) { // one eye: its ray to the calibration plane, depth unknown
        const int e = valid[0] ? 0 : 1;
        const double s = -p_.geometry.distance_m / std::min(d[e].z, -1e-6);
        h.point = o[e] + d[e] * std::min(s, p_.limits.max_depth_m);
        h.depth = glm::length(h.point);
        h.flagged = true;
        flags |= FOVEA_G3D_MONOCULAR;
        reset();
        out.method = FOVEA_VERGENCE_RAY_MIDPOINT;
    } else if (p_.method == VergenceMethod::ScreenDisparity) {
        const V3<double> l = screen_point(g.eye[0].x_px, g.eye[0].y_px), r = screen_point(g.eye[1].x_px, g.eye[1].y_px);
        h = screen_disparity(l.x, l.y, r.x, r.y, p_.ipd_m, p_.geometry.distance_m, p_.limits);
        out.method = FOVEA_VERGENCE_SCREEN_DISPARITY;
    } else if (p_.method == VergenceMethod::RayMidpoint) {
        h = ray_midpoint(o[0], d[0], o[1], d[1], p_.limits);
        out.method = FOVEA_VERGENCE_RAY_MIDPOINT;
    } else {
        h = filtered(o, d, t);
        out.method = FOVEA_VERGENCE_FILTERED;
    }
    if (!all_finite(h.point) || !std::isfinite(h.depth) || !std::isfinite(h.miss) || !std::isfinite(h.vergence_deg)) {
        reset();
        return false; // cannot happen by construction; never publish non-finite
    }
    if (h.flagged) flags |= FOVEA_G3D_DEPTH_FLAGGED;
    for (int e = 0; e < 2; ++e)
        for (int k = 0; k < 3; ++k) {
            const double ov[3] = {o[e].x, o[e].y, o[e].z}, dv[3] = {d[e].x, d[e].y, d[e].z};
            out.origin[e][k] = float(ov[k]);
            out.dir[e][k] = valid[e] ? float(dv[k]) : NAN;
        }
    out.point[0] = float(h.point.x);
    out.point[1] = float(h.point.y);
    out.point[2] = float(h.point.z);
    out.miss_m = float(h.miss);
    out.depth_m = float(h.depth);
    out.vergence_deg = float(h.vergence_deg);
    out.quality = h.flagged ? 0.0f : float(1.0 / (1.0 + h.miss / 0.01)); // 1 cm miss = 0.5
    out.point_world[0] = out.point_world[1] = out.point_world[2] = NAN;
    V3<double> w;
    if (pose && to_world(*pose, h.point, w)) {
        out.point_world[0] = float(w.x);
        out.point_world[1] = float(w.y);
        out.point_world[2] = float(w.z);
        flags |= FOVEA_G3D_WORLD;
    }
    out.h.flags = flags;
    return true;
}

} // namespace fovea

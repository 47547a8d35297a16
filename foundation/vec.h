// 3-vectors and unit quaternions for the 3D gaze stages: GLM's types, templated
// on the scalar so float and double builds can be compared, plus the few
// guarded helpers the stages need (a bad input must not poison a chain).
// Quaternions rotate body-frame vectors into the parent frame, as
// fovea_head_pose.orientation (w, x, y, z); GLM's constructor takes w first.
// GLM leaves default-constructed values uninitialised: write V3<T>{} (zero)
// and identity<T>().
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace fovea {

template <class T>
using V3 = glm::vec<3, T, glm::defaultp>;
template <class T>
using Quat = glm::qua<T, glm::defaultp>;

template <class T>
bool all_finite(const V3<T>& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Unit length; a zero or non-finite vector becomes -z (forward) and *ok = false.
template <class T>
V3<T> normalized(const V3<T>& v, bool* ok = nullptr) {
    const T n = glm::length(v);
    const bool good = n > T(1e-20) && std::isfinite(n);
    if (ok) *ok = good;
    return good ? v * (T(1) / n) : V3<T>{0, 0, -1};
}

template <class T>
Quat<T> identity() {
    return Quat<T>{T(1), T(0), T(0), T(0)};
}

template <class T>
T norm(const Quat<T>& q) {
    return std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
}

// Unit length again; a zero or non-finite quaternion becomes identity (and
// *ok = false), so one bad head-pose record cannot poison a chain.
template <class T>
Quat<T> normalized(const Quat<T>& q, bool* ok = nullptr) {
    const T n = norm(q);
    const bool good = std::isfinite(n) && n > T(1e-12);
    if (ok) *ok = good;
    if (!good) return identity<T>();
    const T s = T(1) / n;
    return Quat<T>{q.w * s, q.x * s, q.y * s, q.z * s};
}

// q v q*, for unit q.
template <class T>
V3<T> rotate(const Quat<T>& q, const V3<T>& v) {
    return q * v;
}

template <class T>
Quat<T> axis_angle(V3<T> axis, T angle_rad) {
    axis = normalized(axis);
    const T s = std::sin(angle_rad / 2);
    return Quat<T>{std::cos(angle_rad / 2), axis.x * s, axis.y * s, axis.z * s};
}

} // namespace fovea

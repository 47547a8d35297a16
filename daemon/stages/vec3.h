// Minimal 3-vector and unit-quaternion maths for the 3D gaze stages,
// templated on the scalar so float and double builds can be compared.
// Quaternions are (w, x, y, z), rotating body-frame vectors into the parent
// frame, as fovea_head_pose.orientation.
#pragma once

#include <cmath>

namespace fovea {

template <class T>
struct V3 {
    T x = 0, y = 0, z = 0;
    V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    V3 operator*(T s) const { return {x * s, y * s, z * s}; }
    T dot(const V3& o) const { return x * o.x + y * o.y + z * o.z; }
    V3 cross(const V3& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }
    T norm() const { return std::sqrt(dot(*this)); }
    bool finite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }
};

template <class T>
V3<T> normalized(const V3<T>& v, bool* ok = nullptr) {
    const T n = v.norm();
    const bool good = n > T(1e-20) && std::isfinite(n);
    if (ok) *ok = good;
    return good ? v * (T(1) / n) : V3<T>{0, 0, -1};
}

template <class T>
struct Quat {
    T w = 1, x = 0, y = 0, z = 0;
    Quat operator*(const Quat& o) const {
        return {w * o.w - x * o.x - y * o.y - z * o.z, w * o.x + x * o.w + y * o.z - z * o.y,
                w * o.y - x * o.z + y * o.w + z * o.x, w * o.z + x * o.y - y * o.x + z * o.w};
    }
    T norm() const { return std::sqrt(w * w + x * x + y * y + z * z); }
    // Unit length again; a zero or non-finite quaternion becomes identity
    // (and *ok = false), so one bad head-pose record cannot poison a chain.
    Quat normalized(bool* ok = nullptr) const {
        const T n = norm();
        const bool good = std::isfinite(n) && n > T(1e-12);
        if (ok) *ok = good;
        if (!good) return {};
        const T s = T(1) / n;
        return {w * s, x * s, y * s, z * s};
    }
    V3<T> rotate(const V3<T>& v) const { // q v q*, for unit q
        const V3<T> u{x, y, z};
        const V3<T> t = u.cross(v) * T(2);
        return v + t * w + u.cross(t);
    }
    static Quat axis_angle(V3<T> axis, T angle_rad) {
        axis = fovea::normalized(axis);
        const T s = std::sin(angle_rad / 2);
        return {std::cos(angle_rad / 2), axis.x * s, axis.y * s, axis.z * s};
    }
};

} // namespace fovea

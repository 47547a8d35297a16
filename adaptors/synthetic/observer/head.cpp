#include "head.h"

#include <cmath>

namespace fovea::sim {

HeadTruth head_at(const HeadParams& p, int64_t t_ns, int bird) {
    constexpr double kPi = 3.14159265358979323846, kRad = kPi / 180;
    double t = double(t_ns) * 1e-9, w = 2 * kPi * p.freq_hz;
    HeadTruth h{};
    double off = (bird - 1) * 6.0;
    h.pos_in[0] = p.base_in[0] + p.sway_in * std::sin(w * t * 0.7) + off;
    h.pos_in[1] = p.base_in[1] + p.sway_in * std::sin(w * t * 0.9 + 1.0) - off / 2;
    h.pos_in[2] = p.base_in[2] + 0.5 * p.sway_in * std::sin(w * t * 1.3 + 2.0);
    h.azimuth_deg = p.yaw_deg * std::sin(w * t);
    h.elevation_deg = p.pitch_deg * std::sin(w * t * 0.65 + 0.5);
    h.roll_deg = p.roll_deg * std::sin(w * t * 1.1 + 1.5);
    double z = h.azimuth_deg * kRad, y = h.elevation_deg * kRad, x = h.roll_deg * kRad;
    double cz = std::cos(z / 2), sz = std::sin(z / 2), cy = std::cos(y / 2), sy = std::sin(y / 2),
           cx = std::cos(x / 2), sx = std::sin(x / 2);
    h.q[0] = cz * cy * cx + sz * sy * sx;
    h.q[1] = cz * cy * sx - sz * sy * cx;
    h.q[2] = cz * sy * cx + sz * cy * sx;
    h.q[3] = sz * cy * cx - cz * sy * sx;
    const double* q = h.q;
    double ww = q[0], xx = q[1], yy = q[2], zz = q[3];
    h.m[0][0] = 1 - 2 * (yy * yy + zz * zz), h.m[0][1] = 2 * (xx * yy - zz * ww), h.m[0][2] = 2 * (xx * zz + yy * ww);
    h.m[1][0] = 2 * (xx * yy + zz * ww), h.m[1][1] = 1 - 2 * (xx * xx + zz * zz), h.m[1][2] = 2 * (yy * zz - xx * ww);
    h.m[2][0] = 2 * (xx * zz - yy * ww), h.m[2][1] = 2 * (yy * zz + xx * ww), h.m[2][2] = 1 - 2 * (xx * xx + yy * yy);
    return h;
}

} // namespace fovea::sim

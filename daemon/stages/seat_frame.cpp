#include "seat_frame.h"

namespace fovea {

Quat<double> seat_rotation(double pitch_deg, double roll_deg) {
    return axis_angle(V3<double>{1, 0, 0}, pitch_deg * kPi / 180) * axis_angle(V3<double>{0, 0, -1}, roll_deg * kPi / 180);
}

void seat_to_room(fovea_head_pose& p, double pitch_deg, double roll_deg, const double pivot_m[3]) {
    const Quat<double> seat = seat_rotation(pitch_deg, roll_deg);
    const Quat<double> qr = seat * Quat<double>{p.orientation[0], p.orientation[1], p.orientation[2], p.orientation[3]};
    const V3<double> pivot{pivot_m[0], pivot_m[1], pivot_m[2]};
    const V3<double> t = rotate(seat, V3<double>{p.position_m[0], p.position_m[1], p.position_m[2]} - pivot) + pivot;
    p.orientation[0] = float(qr.w), p.orientation[1] = float(qr.x), p.orientation[2] = float(qr.y),
    p.orientation[3] = float(qr.z);
    p.position_m[0] = float(t.x), p.position_m[1] = float(t.y), p.position_m[2] = float(t.z);
}

} // namespace fovea

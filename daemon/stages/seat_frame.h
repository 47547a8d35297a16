// The motion seat's frame: a pose measured by a head tracker whose
// transmitter rides the seat, carried into the room by the seat's attitude.
// The one place the seat -> room transform lives (gaze.3d's world point and
// head.world both use it; docs/seat.md, "Gaze on a moving seat").
#pragma once

#include "foundation/geometry.h"
#include "foundation/vec.h"
#include "fovea_protocol.h"

namespace fovea {

// The room frame is the transmitter's frame with the seat at neutral (x
// right, y up, z back, like the head frame): pitch nose up turns about +x,
// roll right side down about the forward axis -z. Degrees.
Quat<double> seat_rotation(double pitch_deg, double roll_deg);

// q_room = q_seat * q_head, p_room = R_seat (p_head - pivot) + pivot, with
// pivot the seat's centre of rotation in the transmitter's frame (metres).
void seat_to_room(fovea_head_pose& p, double pitch_deg, double roll_deg, const double pivot_m[3]);

} // namespace fovea

#include "seat_attitude.h"

#include <cmath>

#include "fovea_ring.h"
#include "fovea_seat.h"

namespace fovea {

bool newest_seat_attitude(const Segment& seg, StreamId seat, int64_t t_ns, SeatAttitude& out) {
    const fovea_stream_desc& d = seg.stream(seat);
    const uint64_t end = fovea_ring_write_seq(&d);
    fovea_seat_state s;
    if (end == 0 || fovea_ring_read(seg.base(), &d, end - 1, &s, sizeof s) != FOVEA_RING_OK) return false;
    if (t_ns - s.h.t_host_ns > kSeatMaxAgeNs) return false;
    out.pitch_deg = std::isfinite(s.pitch_deg) ? s.pitch_deg : s.cmd_pitch_deg;
    out.roll_deg = std::isfinite(s.roll_deg) ? s.roll_deg : s.cmd_roll_deg;
    return std::isfinite(out.pitch_deg) && std::isfinite(out.roll_deg);
}

} // namespace fovea

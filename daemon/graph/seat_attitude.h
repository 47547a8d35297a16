// A seat.state stream as a graph side input: the seat's newest attitude,
// for nodes that carry poses from the seat's frame into the room
// (stages/seat_frame.h). Read lock-free from the ring, never waited on.
#pragma once

#include <cstdint>

#include "segment.h"

namespace fovea {

// A seat record older than this at the sample's time: the attitude is unknown
// (the seat stopped talking), and nothing is guessed.
inline constexpr int64_t kSeatMaxAgeNs = 200'000'000;

struct SeatAttitude {
    double pitch_deg = 0, roll_deg = 0;
};

// The newest record of stream `seat` as seen at t_ns: measured where the
// transport reports it, else the commanded setpoint. False when there is no
// record, it is older than kSeatMaxAgeNs, or neither is finite.
bool newest_seat_attitude(const Segment& seg, StreamId seat, int64_t t_ns, SeatAttitude& out);

} // namespace fovea

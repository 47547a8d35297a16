#include "head_world_node.h"

#include <cmath>

#include "config.h"
#include "fovea_seat.h"
#include "seat_attitude.h"
#include "stages/seat_frame.h"

namespace fovea {

HeadWorldNode::HeadWorldNode(const DaemonConfig& cfg, const Segment& seg, StreamId head, StreamId out,
                             std::string name, StreamId seat)
    : seg_(seg), name_(std::move(name)), in_{head}, out_{out}, seat_{seat} {
    configure(cfg);
}

void HeadWorldNode::configure(const DaemonConfig& cfg) {
    for (int i = 0; i < 3; ++i) pivot_[i] = cfg.vergence.seat_pivot_m[i];
}

void HeadWorldNode::process(StreamId, const void* record, Emitter& out) {
    fovea_head_pose p = *static_cast<const fovea_head_pose*>(record); // device id, times, sensor, flags
    if (seat_[0] != kNoStream) {
        SeatAttitude a;
        if (newest_seat_attitude(seg_, seat_[0], p.h.t_host_ns, a)) {
            seat_to_room(p, a.pitch_deg, a.roll_deg, pivot_);
            p.h.flags |= FOVEA_POSE_SEAT;
        } else {
            // The seat's attitude is unknown: so is the head's place in the
            // room. One record per head record still, marked invalid.
            for (float& v : p.position_m) v = NAN;
            for (float& v : p.orientation) v = NAN;
            p.h.flags &= uint16_t(~(FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION));
        }
    }
    out.emit(out_[0], &p);
}

} // namespace fovea

#include "gaze3d_node.h"

#include <cmath>

#include "fovea_ring.h"
#include "seat_attitude.h"
#include "segment.h"
#include "stage_params.h"
#include "stages/seat_frame.h"

namespace fovea {

namespace {
constexpr int64_t kPoseMaxAgeNs = 200'000'000; // an older pose is stale (head tracker lost)
}

Gaze3DNode::Gaze3DNode(const DaemonConfig& cfg, const Segment& seg, StreamId in, StreamId head, StreamId out,
                       std::string name, double rate_hz, StreamId seat)
    : seg_(seg), name_(std::move(name)), rate_hz_(rate_hz), in_{in}, head_{head}, out_{out},
      seat_(head == kNoStream ? kNoStream : seat), v_(vergence_params(at_rate(cfg, rate_hz))) {
    if (head != kNoStream) side_[side_n_++] = head;
    if (seat_ != kNoStream) side_[side_n_++] = seat_;
    for (int i = 0; i < 3; ++i) pivot_[i] = cfg.vergence.seat_pivot_m[i];
}

void Gaze3DNode::configure(const DaemonConfig& cfg) {
    v_ = Vergence3D(vergence_params(at_rate(cfg, rate_hz_)));
    for (int i = 0; i < 3; ++i) pivot_[i] = cfg.vergence.seat_pivot_m[i];
}

bool Gaze3DNode::compose_seat(fovea_head_pose& p, int64_t t_ns) const {
    SeatAttitude a;
    if (!newest_seat_attitude(seg_, seat_, t_ns, a)) return false; // a seat that stopped talking: attitude unknown
    seat_to_room(p, a.pitch_deg, a.roll_deg, pivot_);
    return true;
}

bool Gaze3DNode::latest_pose(fovea_head_pose& p) const {
    if (head_[0] == kNoStream) return false;
    const fovea_stream_desc& d = seg_.stream(head_[0]);
    uint64_t end = fovea_ring_write_seq(&d);
    return end > 0 && fovea_ring_read(seg_.base(), &d, end - 1, &p, sizeof p) == FOVEA_RING_OK;
}

void Gaze3DNode::process(StreamId, const void* record, Emitter& out) {
    const auto& g = *static_cast<const fovea_gaze_sample*>(record);
    fovea_head_pose pose;
    bool have_pose = latest_pose(pose) && g.h.t_host_ns - pose.h.t_host_ns < kPoseMaxAgeNs;
    if (have_pose && seat_ != kNoStream) have_pose = compose_seat(pose, g.h.t_host_ns);
    fovea_gaze3d r{};
    if (!v_.push(g, have_pose ? &pose : nullptr, r)) return;
    r.h.device_id = g.h.device_id;
    r.h.t_host_ns = g.h.t_host_ns;
    r.h.t_device_ns = g.h.t_device_ns;
    r.source_seq = g.h.seq;
    out.emit(out_[0], &r);
}

} // namespace fovea

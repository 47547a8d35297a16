#include "gaze3d_node.h"

#include <cmath>

#include "foundation/vec.h"
#include "fovea_ring.h"
#include "fovea_seat.h"
#include "segment.h"
#include "stage_params.h"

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

// The room frame is the transmitter's frame with the seat at neutral (x
// right, y up, z back, like the head frame): pitch nose up turns about +x,
// roll right side down about the forward axis -z.
bool Gaze3DNode::seat_to_room(fovea_head_pose& p, int64_t t_ns) const {
    const fovea_stream_desc& d = seg_.stream(seat_);
    uint64_t end = fovea_ring_write_seq(&d);
    fovea_seat_state s;
    if (end == 0 || fovea_ring_read(seg_.base(), &d, end - 1, &s, sizeof s) != FOVEA_RING_OK) return false;
    if (t_ns - s.h.t_host_ns > kPoseMaxAgeNs) return false; // a seat that stopped talking: attitude unknown
    // Measured where the transport reports it, else the commanded setpoint.
    const double pitch = std::isfinite(s.pitch_deg) ? s.pitch_deg : s.cmd_pitch_deg;
    const double roll = std::isfinite(s.roll_deg) ? s.roll_deg : s.cmd_roll_deg;
    if (!std::isfinite(pitch) || !std::isfinite(roll)) return false;
    const Quat<double> seat = axis_angle(V3<double>{1, 0, 0}, pitch * kPi / 180) *
                              axis_angle(V3<double>{0, 0, -1}, roll * kPi / 180);
    const Quat<double> q{p.orientation[0], p.orientation[1], p.orientation[2], p.orientation[3]};
    const Quat<double> qr = seat * q;
    const V3<double> pivot{pivot_[0], pivot_[1], pivot_[2]};
    const V3<double> t = rotate(seat, V3<double>{p.position_m[0], p.position_m[1], p.position_m[2]} - pivot) + pivot;
    p.orientation[0] = float(qr.w), p.orientation[1] = float(qr.x), p.orientation[2] = float(qr.y),
    p.orientation[3] = float(qr.z);
    p.position_m[0] = float(t.x), p.position_m[1] = float(t.y), p.position_m[2] = float(t.z);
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
    if (have_pose && seat_ != kNoStream) have_pose = seat_to_room(pose, g.h.t_host_ns);
    fovea_gaze3d r{};
    if (!v_.push(g, have_pose ? &pose : nullptr, r)) return;
    r.h.device_id = g.h.device_id;
    r.h.t_host_ns = g.h.t_host_ns;
    r.h.t_device_ns = g.h.t_device_ns;
    r.source_seq = g.h.seq;
    out.emit(out_[0], &r);
}

} // namespace fovea

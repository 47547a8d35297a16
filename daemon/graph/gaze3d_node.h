// Graph node: raw binocular gaze -> 3D gaze (vergence point; world point when
// the head stream has a pose). The head pose is a declared side input: the
// node reads the newest record of the head ring and is never run by the head
// device's thread. When the head tracker's transmitter rides a motion seat
// ([vergence] transmitter = "seat"), the seat's state is a second side input
// and the world transform composes its attitude (docs/seat.md).
#pragma once

#include <array>
#include <string>

#include "stage_graph.h"
#include "stages/vergence.h"

namespace fovea {

class Gaze3DNode final : public Node {
public:
    // head: the side input (kNoStream: none, no world point).
    Gaze3DNode(const DaemonConfig& cfg, const Segment& seg, StreamId in = FOVEA_STREAM_GAZE,
               StreamId head = FOVEA_STREAM_HEAD_POSE, StreamId out = FOVEA_STREAM_GAZE_3D,
               std::string name = "vergence", double rate_hz = 0, StreamId seat = kNoStream);
    std::string_view name() const override { return name_; }
    std::span<const StreamId> inputs() const override { return in_; }
    std::span<const StreamId> side_inputs() const override {
        return std::span<const StreamId>(side_.data(), side_n_);
    }
    std::span<const StreamId> outputs() const override { return out_; }
    void process(StreamId, const void* record, Emitter& out) override;
    void reset() override { v_.reset(); }
    void configure(const DaemonConfig& cfg) override;

private:
    bool latest_pose(fovea_head_pose& p) const;
    // Pose relative to the seat -> pose in the room, by the seat's newest attitude.
    bool compose_seat(fovea_head_pose& p, int64_t t_ns) const;

    const Segment& seg_;
    std::string name_;
    double rate_hz_;
    std::array<StreamId, 1> in_, head_, out_;
    StreamId seat_;
    std::array<StreamId, 2> side_{};
    size_t side_n_ = 0;
    double pivot_[3] = {0, 0, 0};
    Vergence3D v_;
};

} // namespace fovea

// Graph node: raw binocular gaze -> gaze.3d (vergence point; world point when
// the head stream has a pose). The head pose is a side input read from the
// segment's head ring, so the head device's thread never runs this node.
#pragma once

#include "stage_graph.h"
#include "stages/vergence.h"

namespace fovea {

class Segment;

class Gaze3DNode final : public Stage {
public:
    Gaze3DNode(const DaemonConfig& cfg, const Segment& seg);
    std::string_view name() const override { return "vergence"; }
    std::span<const fovea_stream_id> inputs() const override { return kIn; }
    std::span<const fovea_stream_id> outputs() const override { return kOut; }
    void process(fovea_stream_id, const void* record, Emitter& out) override;
    void reset() override { v_.reset(); }
    void configure(const DaemonConfig& cfg) override;

private:
    static constexpr fovea_stream_id kIn[] = {FOVEA_STREAM_GAZE};
    static constexpr fovea_stream_id kOut[] = {FOVEA_STREAM_GAZE_3D};
    bool latest_pose(fovea_head_pose& p) const;

    const Segment& seg_;
    Vergence3D v_;
};

} // namespace fovea

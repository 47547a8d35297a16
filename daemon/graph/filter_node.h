// Graph node: raw gaze -> filtered gaze (1€ by default; the filter kind and
// its parameters come from [filter]). Filters per eye in degrees.
#pragma once

#include <array>
#include <string>

#include "stage_graph.h"
#include "stages/gaze_filter.h"

namespace fovea {

class FilterNode final : public Node {
public:
    FilterNode(const DaemonConfig& cfg, StreamId in = FOVEA_STREAM_GAZE, StreamId out = FOVEA_STREAM_GAZE_FILTERED,
               std::string name = "filter", double rate_hz = 0);
    std::string_view name() const override { return name_; }
    std::span<const StreamId> inputs() const override { return in_; }
    std::span<const StreamId> outputs() const override { return out_; }
    void process(StreamId, const void* record, Emitter& out) override;
    void reset() override { f_.reset(); }
    void configure(const DaemonConfig& cfg) override;

private:
    std::string name_;
    double rate_hz_;
    std::array<StreamId, 1> in_, out_;
    GazeFilter f_;
};

} // namespace fovea

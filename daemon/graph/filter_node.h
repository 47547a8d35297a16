// Graph node: raw gaze -> gaze.filtered (1€ by default; the filter kind and
// its parameters come from [filter]). Filters per eye in degrees.
#pragma once

#include "stage_graph.h"
#include "stages/gaze_filter.h"

namespace fovea {

class FilterNode final : public Stage {
public:
    explicit FilterNode(const DaemonConfig& cfg);
    std::string_view name() const override { return "filter"; }
    std::span<const fovea_stream_id> inputs() const override { return kIn; }
    std::span<const fovea_stream_id> outputs() const override { return kOut; }
    void process(fovea_stream_id, const void* record, Emitter& out) override;
    void reset() override { f_.reset(); }
    void configure(const DaemonConfig& cfg) override;

private:
    static constexpr fovea_stream_id kIn[] = {FOVEA_STREAM_GAZE};
    static constexpr fovea_stream_id kOut[] = {FOVEA_STREAM_GAZE_FILTERED};
    GazeFilter f_;
};

} // namespace fovea

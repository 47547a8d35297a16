// Graph node: raw gaze -> filtered gaze with the 1€ filter per eye and axis.
#pragma once

#include <array>

#include "config.h"
#include "stage_graph.h"
#include "stages/one_euro.h"

namespace fovea {

class FilterNode final : public Stage {
public:
    FilterNode(const FilterConfig& cfg, const Screen& screen);
    std::string_view name() const override { return "filter.one_euro"; }
    std::span<const fovea_stream_id> inputs() const override { return kIn; }
    std::span<const fovea_stream_id> outputs() const override { return kOut; }
    void process(fovea_stream_id, const void* record, Emitter& out) override;
    void reset() override;
    void configure(const DaemonConfig& cfg) override;

private:
    void set(const FilterConfig& cfg, const Screen& screen);
    static constexpr fovea_stream_id kIn[] = {FOVEA_STREAM_GAZE};
    static constexpr fovea_stream_id kOut[] = {FOVEA_STREAM_GAZE_FILTERED};
    Screen screen_;
    std::array<OneEuro, 4> f_; // left x, left y, right x, right y (pixels)
};

} // namespace fovea

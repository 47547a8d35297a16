// Graph node: raw gaze -> gaze.predicted (the GazePredictor's model state at
// each sample, for clients that ask "where will the eye be at time t" with
// fovea_predict_gaze). Runs only while someone reads gaze.predicted; reads raw
// gaze (not filtered) because every millisecond of lag is horizon lost.
#pragma once

#include <memory>

#include "stage_graph.h"
#include "stages/gaze_predictor.h"

namespace fovea {

class PredictNode final : public Stage {
public:
    explicit PredictNode(const DaemonConfig& cfg);
    std::string_view name() const override { return "predict"; }
    std::span<const fovea_stream_id> inputs() const override { return kIn; }
    std::span<const fovea_stream_id> outputs() const override { return kOut; }
    void process(fovea_stream_id, const void* record, Emitter& out) override;
    void reset() override;
    void configure(const DaemonConfig& cfg) override;

private:
    static constexpr fovea_stream_id kIn[] = {FOVEA_STREAM_GAZE};
    static constexpr fovea_stream_id kOut[] = {FOVEA_STREAM_GAZE_PREDICTED};
    std::unique_ptr<GazePredictor> pred_;
};

} // namespace fovea

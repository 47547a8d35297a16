// Graph node: raw gaze -> gaze.predicted (the GazePredictor's model state at
// each sample, for clients that ask "where will the eye be at time t" with
// fovea_predict_gaze). Runs only while someone reads gaze.predicted; reads raw
// gaze (not filtered) because every millisecond of lag is horizon lost.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "stage_graph.h"
#include "stages/gaze_predictor.h"

namespace fovea {

class PredictNode final : public Node {
public:
    PredictNode(const DaemonConfig& cfg, StreamId in, StreamId out, std::string name = "predict", double rate_hz = 0);
    std::string_view name() const override { return name_; }
    std::span<const StreamId> inputs() const override { return in_; }
    std::span<const StreamId> outputs() const override { return out_; }
    void process(StreamId, const void* record, Emitter& out) override;
    void reset() override;
    void configure(const DaemonConfig& cfg) override;

private:
    std::string name_;
    double rate_hz_;
    std::array<StreamId, 1> in_, out_;
    std::unique_ptr<GazePredictor> pred_;
};

} // namespace fovea

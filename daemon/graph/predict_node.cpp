#include "predict_node.h"

#include "stage_params.h"

namespace fovea {

namespace {
GazePredictorParams predict_params(const DaemonConfig& c) {
    GazePredictorParams p; // the rest: the cross-validated defaults (docs/accuracy.md)
    p.geometry = c.screen;
    p.eye = c.events.eye == "left"    ? GazePredictorParams::Eye::Left
            : c.events.eye == "right" ? GazePredictorParams::Eye::Right
                                      : GazePredictorParams::Eye::Average;
    p.rate_hz = c.eye_rate_hz;
    return p;
}
} // namespace

PredictNode::PredictNode(const DaemonConfig& cfg, StreamId in, StreamId out, std::string name, double rate_hz)
    : name_(std::move(name)), rate_hz_(rate_hz), in_{in}, out_{out} {
    configure(cfg);
}

void PredictNode::configure(const DaemonConfig& cfg) {
    pred_ = std::make_unique<GazePredictor>(predict_params(at_rate(cfg, rate_hz_)));
}

void PredictNode::reset() { pred_->reset(); }

void PredictNode::process(StreamId, const void* record, Emitter& out) {
    const auto& g = *static_cast<const fovea_gaze_sample*>(record);
    fovea_gaze_prediction p = pred_->push(g);
    // The model runs on the device clock when there is one (regular sample
    // spacing); clients ask in CLOCK_MONOTONIC, so publish host times.
    const int64_t shift = g.h.t_host_ns - p.t0_ns;
    p.t0_ns += shift;
    if (p.saccade_onset_ns != FOVEA_TIME_NONE) p.saccade_onset_ns += shift;
    if (p.landing_ns != FOVEA_TIME_NONE) p.landing_ns += shift;
    p.h.device_id = g.h.device_id;
    p.h.t_host_ns = g.h.t_host_ns;
    p.h.t_device_ns = g.h.t_device_ns;
    out.emit(out_[0], &p);
}

} // namespace fovea

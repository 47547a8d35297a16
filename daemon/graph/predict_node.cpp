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

PredictNode::PredictNode(const DaemonConfig& cfg) { configure(cfg); }

void PredictNode::configure(const DaemonConfig& cfg) { pred_ = std::make_unique<GazePredictor>(predict_params(cfg)); }

void PredictNode::reset() { pred_->reset(); }

void PredictNode::process(fovea_stream_id, const void* record, Emitter& out) {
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
    out.emit(FOVEA_STREAM_GAZE_PREDICTED, &p);
}

} // namespace fovea

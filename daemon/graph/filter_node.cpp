#include "filter_node.h"

#include <cmath>

namespace fovea {

FilterNode::FilterNode(const FilterConfig& cfg, const Screen& screen) { set(cfg, screen); }

void FilterNode::configure(const DaemonConfig& cfg) { set(cfg.filter, cfg.screen); }

void FilterNode::set(const FilterConfig& cfg, const Screen& screen) {
    screen_ = screen;
    // The filter runs in pixels; beta is configured per degree, so scale it:
    // |dx| in px/s = px_per_deg * |dx| in deg/s.
    OneEuroParams p;
    p.mincutoff_hz = cfg.mincutoff_hz;
    p.dcutoff_hz = cfg.dcutoff_hz;
    p.beta = cfg.beta_per_deg / screen.px_per_deg();
    for (auto& f : f_) f = OneEuro(p);
}

void FilterNode::reset() {
    for (auto& f : f_) f.reset();
}

void FilterNode::process(fovea_stream_id, const void* record, Emitter& out) {
    const auto& raw = *static_cast<const fovea_gaze_sample*>(record);
    fovea_gaze_sample s = raw;
    s.h.type = FOVEA_REC_GAZE_FILTERED;
    s.source_seq = raw.h.seq;
    // Device time when the device has a clock: free of host scheduling jitter.
    const int64_t t_ns = raw.h.t_device_ns != FOVEA_TIME_NONE ? raw.h.t_device_ns : raw.h.t_host_ns;
    const double t = double(t_ns) * 1e-9;
    for (int e = 0; e < 2; ++e) {
        fovea_eye& eye = s.eye[e];
        OneEuro& fx = f_[2 * e];
        OneEuro& fy = f_[2 * e + 1];
        if (!(eye.valid & FOVEA_EYE_GAZE) || !std::isfinite(eye.x_px) || !std::isfinite(eye.y_px)) {
            fx.reset(); // blink / track loss / bad device value: restart afterwards
            fy.reset();
            eye.valid &= ~FOVEA_EYE_GAZE;
            continue;
        }
        eye.x_px = float(fx(eye.x_px, t));
        eye.y_px = float(fy(eye.y_px, t));
        eye.x_norm = float(eye.x_px / screen_.width_px);
        eye.y_norm = float(eye.y_px / screen_.height_px);
    }
    out.emit(FOVEA_STREAM_GAZE_FILTERED, &s);
}

} // namespace fovea

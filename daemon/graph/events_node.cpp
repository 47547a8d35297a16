#include "events_node.h"

#include <cmath>

#include "stage_params.h"

namespace fovea {

EventsNode::EventsNode(const DaemonConfig& cfg, StreamId in, StreamId events_out, StreamId metrics_out,
                       std::string name, double rate_hz)
    : name_(std::move(name)), rate_hz_(rate_hz), input_{in}, events_(events_out), metrics_(metrics_out) {
    for (StreamId o : {events_out, metrics_out})
        if (o != kNoStream) outs_[n_out_++] = o;
    configure(cfg);
}

void EventsNode::configure(const DaemonConfig& base) {
    const DaemonConfig cfg = at_rate(base, rate_hz_);
    det_ = std::make_unique<EventDetector>(event_params(cfg));
    met_ = std::make_unique<Metrics>(metrics_params(cfg));
    index_ = 0;
}

void EventsNode::reset() {
    det_->reset();
    met_->reset();
    index_ = 0;
}

void EventsNode::process(StreamId, const void* record, Emitter& out) {
    const auto& g = *static_cast<const fovea_gaze_sample*>(record);
    out_ = &out;
    in_ = &g;
    metrics_on_ = metrics_ != kNoStream && out.wanted(metrics_);
    // Mean pupil of the valid eyes, remembered until the detector reaches this sample.
    float sum = 0;
    int n = 0;
    for (const fovea_eye& e : g.eye)
        if ((e.valid & FOVEA_EYE_PUPIL) && std::isfinite(e.pupil_mm) && e.pupil_mm > 0) sum += e.pupil_mm, ++n;
    pupil_[index_ % kPupilRing] = n ? sum / float(n) : NAN;
    ++index_;
    det_->push(g, *this);
    if (metrics_on_) {
        fovea_metrics m{};
        const int64_t now = g.h.t_device_ns != FOVEA_TIME_NONE ? g.h.t_device_ns : g.h.t_host_ns;
        if (met_->poll(now, m)) {
            m.h.device_id = g.h.device_id;
            m.h.t_host_ns = g.h.t_host_ns;
            m.h.t_device_ns = g.h.t_device_ns;
            out.emit(metrics_, &m);
        }
    }
    out_ = nullptr;
}

void EventsNode::on_sample(const LabelledSample& s) {
    if (!metrics_on_) return;
    float pupil = pupil_[s.index % kPupilRing];
    const bool gaze_ok = std::isfinite(s.x_deg) && std::isfinite(s.y_deg);
    met_->on_gaze(s.t_ns, s.x_deg, s.y_deg, gaze_ok, std::isfinite(pupil) ? pupil : 0.0, std::isfinite(pupil));
}

void EventsNode::on_event(const fovea_event& e) {
    if (metrics_on_ && e.phase == FOVEA_PHASE_OFFSET) met_->on_event(e);
    if (events_ == kNoStream || !out_->wanted(events_)) return;
    fovea_event ev = e;
    ev.h.device_id = in_->h.device_id;
    ev.h.t_host_ns = in_->h.t_host_ns; // when the decision was made
    ev.h.t_device_ns = in_->h.t_device_ns;
    out_->emit(events_, &ev);
}

} // namespace fovea

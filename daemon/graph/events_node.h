// Graph node: raw gaze -> events (fixation, saccade, PSO, blink, pursuit) and
// metrics (concentration and friends). One node for both because the metrics
// are computed from the detector's labelled samples on the same delayed time
// base; metrics are computed only while someone wants them.
#pragma once

#include <array>
#include <memory>

#include "stage_graph.h"
#include "stages/event_detector.h"
#include "stages/metrics.h"

namespace fovea {

class EventsNode final : public Stage, private EventSink {
public:
    explicit EventsNode(const DaemonConfig& cfg);
    std::string_view name() const override { return "events"; }
    std::span<const fovea_stream_id> inputs() const override { return kIn; }
    std::span<const fovea_stream_id> outputs() const override { return kOut; }
    void process(fovea_stream_id, const void* record, Emitter& out) override;
    void reset() override;
    void configure(const DaemonConfig& cfg) override;

private:
    static constexpr fovea_stream_id kIn[] = {FOVEA_STREAM_GAZE};
    static constexpr fovea_stream_id kOut[] = {FOVEA_STREAM_EVENTS, FOVEA_STREAM_METRICS};
    void on_sample(const LabelledSample& s) override;
    void on_event(const fovea_event& e) override;

    // ~120 KB of windows each: on the heap, sized once.
    std::unique_ptr<EventDetector> det_;
    std::unique_ptr<Metrics> met_;
    // The detector answers 100 ms late: pupil values wait here by sample index.
    static constexpr size_t kPupilRing = 4096;
    std::array<float, kPupilRing> pupil_{};
    uint64_t index_ = 0;
    Emitter* out_ = nullptr;     // valid during process()
    const fovea_gaze_sample* in_ = nullptr;
    bool metrics_on_ = false;
};

} // namespace fovea

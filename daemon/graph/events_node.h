// Graph node: raw gaze -> events (fixation, saccade, PSO, blink, pursuit) and
// metrics (concentration and friends). One node for both because the metrics
// are computed from the detector's labelled samples on the same delayed time
// base; metrics are computed only while someone wants them.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "stage_graph.h"
#include "stages/event_detector.h"
#include "stages/metrics.h"

namespace fovea {

class EventsNode final : public Node, private EventSink {
public:
    // events_out / metrics_out: kNoStream when that output is not wanted here.
    explicit EventsNode(const DaemonConfig& cfg, StreamId in = FOVEA_STREAM_GAZE,
                        StreamId events_out = FOVEA_STREAM_EVENTS, StreamId metrics_out = FOVEA_STREAM_METRICS,
                        std::string name = "events", double rate_hz = 0);
    std::string_view name() const override { return name_; }
    std::span<const StreamId> inputs() const override { return input_; }
    std::span<const StreamId> outputs() const override { return {outs_.data(), n_out_}; }
    void process(StreamId, const void* record, Emitter& out) override;
    void reset() override;
    void configure(const DaemonConfig& cfg) override;

private:
    std::string name_;
    double rate_hz_;
    std::array<StreamId, 1> input_;
    StreamId events_, metrics_;
    std::array<StreamId, 2> outs_{};
    size_t n_out_ = 0;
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

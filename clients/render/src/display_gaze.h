// Gaze at display time for fovea-view (issue 13): the renderer asks where the
// eye will be when its frame is scanned out (`--predict MS` after the gaze is
// polled) through libfovea's fovea_predict_gaze on the daemon's
// gaze.predicted stream; focus, LOD and the gaze effects follow that point.
// DisplayErrorLog measures the foveal error at display time with and without
// prediction against a noise-free twin of the eye tracker (`--display-error`).
// Evaluating predictions needs libfovea (fovea_predict_gaze).
#pragma once

#include "fovea_protocol.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace fovea::render {

// One frame's view of the gaze, in normalized screen units.
struct DisplayFrame {
    int64_t poll_ns = 0;          // CLOCK_MONOTONIC when the renderer took its gaze
    glm::vec2 filtered{0}, raw{0}; // newest filtered / raw sample (the no-prediction baselines)
    bool have_pred = false;
    fovea_gaze_prediction pred{}; // the newest gaze.predicted record, as read
    int64_t offset_ns = INT64_MAX; // host - model clock of the primary device then (set by the log)
};

// Truth: one sample of the noise-free twin device (its own model clock).
struct TruthSample {
    int64_t t_model_ns;
    glm::vec2 pos; // normalized
};

struct DisplayErrorSettings {
    std::vector<double> latencies_ms{0, 5, 10, 15, 20, 30};
    double deg_per_px = 0; // 0: from the prediction records
    double screen_w_px = 0, screen_h_px = 0;
    double saccade_dps = 30; // truth speed above this at display time: a "saccade" frame
};

class DisplayErrorLog {
public:
    void add_frame(const DisplayFrame& f);
    void add_truth(const TruthSample& s) { truth_.push_back(s); }
    // The primary device's host-minus-model clock offset, from one of its
    // samples (t_host - t_device); the minimum over samples is kept (the
    // least-delayed sample is closest to the model clock's start), until the
    // device clock goes back (a restarted device). Frames take the offset in
    // force when they are added.
    void add_clock_pair(int64_t t_host_ns, int64_t t_device_ns);
    size_t frames() const { return frames_.size(); }
    // JSON report (nlohmann dump): per latency, mean / median / p90 error in
    // degrees with prediction (falling back to filtered when the prediction
    // is not valid, as the renderer does), with filtered and with raw gaze.
    std::string report(const DisplayErrorSettings& s, int configured_latency_ms);

private:
    bool truth_at(int64_t t_model_ns, glm::vec2& pos, double& speed_px_s, double w, double h) const;
    std::vector<DisplayFrame> frames_;
    std::vector<TruthSample> truth_; // sorted by model time in report()
    int64_t offset_ns_ = INT64_MAX, last_device_ns_ = INT64_MIN;
};

} // namespace fovea::render

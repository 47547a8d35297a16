#include "display_gaze.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#ifdef FOVEA_VIEW_HAVE_LIBFOVEA
#include <fovea/fovea.h>
#endif

namespace fovea::render {

void DisplayErrorLog::add_clock_pair(int64_t t_host_ns, int64_t t_device_ns) {
    if (t_device_ns == FOVEA_TIME_NONE) return;
    // A device clock that goes back is a restarted device (its model path
    // starts over): a new offset, not a smaller one.
    if (t_device_ns < last_device_ns_) offset_ns_ = INT64_MAX;
    last_device_ns_ = t_device_ns;
    offset_ns_ = std::min(offset_ns_, t_host_ns - t_device_ns);
}

void DisplayErrorLog::add_frame(const DisplayFrame& f) {
    frames_.push_back(f);
    frames_.back().offset_ns = offset_ns_;
}

// Linear interpolation between the truth samples around t; false outside
// them or across a gap (blink: the twin reports no gaze).
bool DisplayErrorLog::truth_at(int64_t t, glm::vec2& pos, double& speed_px_s, double w, double h) const {
    auto it = std::lower_bound(truth_.begin(), truth_.end(), t,
                               [](const TruthSample& s, int64_t v) { return s.t_model_ns < v; });
    if (it == truth_.begin() || it == truth_.end()) return false;
    const TruthSample& b = *it;
    const TruthSample& a = *(it - 1);
    const int64_t dt = b.t_model_ns - a.t_model_ns;
    if (dt <= 0 || dt > 20'000'000) return false;
    const float f = static_cast<float>(double(t - a.t_model_ns) / double(dt));
    pos = a.pos + (b.pos - a.pos) * f;
    const glm::dvec2 d((b.pos.x - a.pos.x) * w, (b.pos.y - a.pos.y) * h);
    speed_px_s = glm::length(d) / (double(dt) * 1e-9);
    return true;
}

namespace {

struct Stats {
    std::vector<double> v;
    nlohmann::json json() const {
        if (v.empty()) return {{"n", 0}};
        std::vector<double> s = v;
        std::sort(s.begin(), s.end());
        double sum = 0;
        for (double x : s) sum += x;
        auto q = [&](double p) { return s[std::min(s.size() - 1, static_cast<size_t>(p * double(s.size() - 1) + 0.5))]; };
        return {{"n", s.size()}, {"mean_deg", sum / double(s.size())}, {"median_deg", q(0.5)}, {"p90_deg", q(0.9)}};
    }
};

} // namespace

std::string DisplayErrorLog::report(const DisplayErrorSettings& st, int configured_latency_ms) {
#ifndef FOVEA_VIEW_HAVE_LIBFOVEA
    (void)st;
    (void)configured_latency_ms;
    throw std::runtime_error("--display-error: fovea-view was built without libfovea (fovea_predict_gaze)");
#else
    if (offset_ns_ == INT64_MAX) throw std::runtime_error("--display-error: no gaze sample carried a device time");
    // The twin's path is a function of model time, so after a restart of
    // either device its samples still line up by model time.
    std::stable_sort(truth_.begin(), truth_.end(), [](const TruthSample& a, const TruthSample& b) { return a.t_model_ns < b.t_model_ns; });
    double w = st.screen_w_px, h = st.screen_h_px, dpp = st.deg_per_px;
    for (const DisplayFrame& f : frames_)
        if (f.have_pred && f.pred.screen_w_px > 0) {
            if (w <= 0) w = f.pred.screen_w_px, h = f.pred.screen_h_px;
            if (dpp <= 0) dpp = f.pred.deg_per_px;
            break;
        }
    if (w <= 0 || h <= 0 || dpp <= 0) throw std::runtime_error("--display-error: no gaze.predicted record (screen size unknown)");
    nlohmann::json out;
    out["frames"] = frames_.size();
    out["truth_samples"] = truth_.size();
    out["configured_latency_ms"] = configured_latency_ms;
    out["deg_per_px"] = dpp;
    out["screen_px"] = {w, h};
    out["saccade_dps"] = st.saccade_dps;
    for (double lat : st.latencies_ms) {
        Stats pred, filt, raw, pred_s, filt_s, raw_s, pred_f, filt_f, raw_f;
        int fallback = 0, used = 0;
        for (const DisplayFrame& f : frames_) {
            const int64_t scanout = f.poll_ns + static_cast<int64_t>(std::llround(lat * 1e6));
            glm::vec2 truth;
            double speed = 0;
            if (f.offset_ns == INT64_MAX || !truth_at(scanout - f.offset_ns, truth, speed, w, h)) continue;
            glm::vec2 p = f.filtered;
            fovea_gaze_estimate e{};
            if (f.have_pred && fovea_predict_gaze(&f.pred, scanout, &e) == FOVEA_OK && e.valid)
                p = {e.x_norm, e.y_norm};
            else
                ++fallback;
            ++used;
            auto err = [&](glm::vec2 g) { return std::hypot((g.x - truth.x) * w, (g.y - truth.y) * h) * dpp; };
            const bool sac = speed * dpp > st.saccade_dps;
            for (auto [all, part, g] : {std::tuple{&pred, sac ? &pred_s : &pred_f, p},
                                        std::tuple{&filt, sac ? &filt_s : &filt_f, f.filtered},
                                        std::tuple{&raw, sac ? &raw_s : &raw_f, f.raw}}) {
                all->v.push_back(err(g));
                part->v.push_back(err(g));
            }
        }
        nlohmann::json j;
        j["latency_ms"] = lat;
        j["frames_scored"] = used;
        j["prediction_fallbacks"] = fallback;
        j["predicted"] = pred.json();
        j["filtered"] = filt.json();
        j["raw"] = raw.json();
        j["saccade"] = {{"predicted", pred_s.json()}, {"filtered", filt_s.json()}, {"raw", raw_s.json()}};
        j["slow"] = {{"predicted", pred_f.json()}, {"filtered", filt_f.json()}, {"raw", raw_f.json()}};
        out["latencies"].push_back(j);
    }
    return out.dump(2);
#endif
}

} // namespace fovea::render

#include "eye_behaviour.h"

#include <algorithm>
#include <cmath>

namespace fovea::render {

namespace {
constexpr double kPathSeconds = 3.0, kDispersionDeg = 1.0, kMinFixationS = 0.1;
constexpr size_t kMaxFixations = 12;
} // namespace

double EyeBehaviour::dispersion_deg(size_t from) const {
    glm::vec2 lo(1e9f), hi(-1e9f);
    for (size_t i = from; i < path_.size(); ++i) {
        lo = glm::min(lo, path_[i].second);
        hi = glm::max(hi, path_[i].second);
    }
    const glm::vec2 d = (hi - lo) * deg_per_norm_;
    return d.x + d.y; // I-DT dispersion (Salvucci & Goldberg 2000)
}

void EyeBehaviour::update(double t, glm::vec2 g, bool valid) {
    if (!valid) return;
    path_.emplace_back(t, g);
    while (!path_.empty() && path_.front().first < t - kPathSeconds) {
        path_.pop_front();
        if (window_start_ > 0) --window_start_;
    }
    if (dispersion_deg(window_start_) > kDispersionDeg) {
        open_ = false;
        window_start_ = path_.size() - 1; // new candidate starts here
        return;
    }
    const double dur = t - path_[window_start_].first;
    if (dur < kMinFixationS) return;
    glm::vec2 c(0);
    for (size_t i = window_start_; i < path_.size(); ++i) c += path_[i].second;
    c /= static_cast<float>(path_.size() - window_start_);
    if (!open_) {
        fixations_.push_back({c, path_[window_start_].first, dur});
        if (fixations_.size() > kMaxFixations) fixations_.pop_front();
        open_ = true;
    } else {
        fixations_.back().centre = c;
        fixations_.back().duration_s = dur;
    }
}

double EyeBehaviour::concentration() const {
    if (path_.size() < 2) return 1.0;
    const double t_end = path_.back().first;
    glm::dvec2 mean(0);
    size_t n = 0;
    for (const auto& [t, p] : path_)
        if (t >= t_end - 2.0) {
            mean += glm::dvec2(p * deg_per_norm_);
            ++n;
        }
    mean /= static_cast<double>(n);
    double ss = 0;
    for (const auto& [t, p] : path_)
        if (t >= t_end - 2.0) {
            const glm::dvec2 d = glm::dvec2(p * deg_per_norm_) - mean;
            ss += glm::dot(d, d);
        }
    return std::exp(-std::sqrt(ss / static_cast<double>(n)) / 5.0);
}

} // namespace fovea::render

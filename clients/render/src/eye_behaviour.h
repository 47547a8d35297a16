// Recent eye behaviour for the observer view (seed 000 §6): scanpath of the
// last seconds, fixations found by dispersion (I-DT: <= 1 deg for >= 100 ms)
// and a concentration factor from the amplitude of recent eye movements,
// exp(-rms_dispersion_deg / 5) over the last 2 s (1 = steady gaze). When the
// daemon publishes metrics, its concentration is shown instead.
#pragma once

#include <glm/glm.hpp>

#include <deque>

namespace fovea::render {

struct Fixation {
    glm::vec2 centre{0};
    double start_s = 0, duration_s = 0;
};

class EyeBehaviour {
public:
    // deg_per_norm: degrees of visual angle per normalized screen unit (x, y).
    explicit EyeBehaviour(glm::vec2 deg_per_norm) : deg_per_norm_(deg_per_norm) {}
    void update(double t_s, glm::vec2 gaze, bool valid);
    const std::deque<std::pair<double, glm::vec2>>& scanpath() const { return path_; }
    const std::deque<Fixation>& fixations() const { return fixations_; } // newest last
    bool in_fixation() const { return open_; }
    double concentration() const;

private:
    double dispersion_deg(size_t from) const;
    glm::vec2 deg_per_norm_;
    std::deque<std::pair<double, glm::vec2>> path_;
    std::deque<Fixation> fixations_;
    size_t window_start_ = 0; // first sample of the candidate fixation in path_
    bool open_ = false;
};

} // namespace fovea::render

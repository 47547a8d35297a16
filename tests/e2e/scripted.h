// The scripted synthetic tracker used by the end-to-end tests: two targets,
// no noise, so every raw sample is on the path between them.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include <fmt/format.h>

namespace fovea::test {

struct ScriptTarget {
    double x, y;
};
inline constexpr ScriptTarget kTargetA{0.25, 0.5}, kTargetB{0.75, 0.3};

inline std::string scripted_config(int rate_hz = 500, const std::string& extra = "") {
    return fmt::format(R"([udp]
port = 0

[[device]]
name = "scripted"
driver = "synthetic"
mode = "scripted"
rate_hz = {}
noise_deg = 0
script = [{{x = {}, y = {}, dwell_ms = 400}}, {{x = {}, y = {}, dwell_ms = 400}}]
{}
)",
                       rate_hz, kTargetA.x, kTargetA.y, kTargetB.x, kTargetB.y, extra);
}

// Distance of (x, y) to the nearest target.
inline double target_distance(double x, double y) {
    return std::min(std::hypot(x - kTargetA.x, y - kTargetA.y), std::hypot(x - kTargetB.x, y - kTargetB.y));
}

// Whether (x, y) lies near the segment between the targets (saccades, PSO).
inline bool on_path(double x, double y, double tol) {
    double dx = kTargetB.x - kTargetA.x, dy = kTargetB.y - kTargetA.y;
    double t = ((x - kTargetA.x) * dx + (y - kTargetA.y) * dy) / (dx * dx + dy * dy);
    t = std::clamp(t, -0.15, 1.15); // PSO overshoots a little
    return std::hypot(x - (kTargetA.x + t * dx), y - (kTargetA.y + t * dy)) < tol;
}

} // namespace fovea::test

// The scripted synthetic tracker used by the end-to-end tests: two targets,
// no noise, so every raw sample is on the path between them. Its script is
// tests/data/scripted_tracker.toml, which the Python tests read too.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace fovea::test {

struct ScriptTarget {
    double x, y;
};

struct ScriptFixture {
    ScriptTarget a{}, b{};
    int dwell_ms = 0;
    double noise_deg = 0, blink_rate_hz = 0;
};

// tests/data/scripted_tracker.toml, read once; a missing or malformed file
// throws, naming it.
inline const ScriptFixture& script_fixture() {
    static const ScriptFixture f = [] {
        const std::string path = std::string(FOVEA_SOURCE_DIR) + "/tests/data/scripted_tracker.toml";
        const toml::table t = toml::parse_file(path);
        const toml::array* targets = t["targets"].as_array();
        if (!targets || targets->size() != 2) throw std::runtime_error(path + ": 'targets' must hold two targets");
        auto target = [&](size_t i) {
            const auto& g = *(*targets)[i].as_table();
            auto x = g["x"].value<double>(), y = g["y"].value<double>();
            if (!x || !y) throw std::runtime_error(path + ": a target needs x and y");
            return ScriptTarget{*x, *y};
        };
        ScriptFixture s{target(0), target(1), t["dwell_ms"].value_or(0), t["noise_deg"].value_or(-1.0),
                        t["blink_rate_hz"].value_or(-1.0)};
        if (s.dwell_ms <= 0 || s.noise_deg < 0 || s.blink_rate_hz < 0)
            throw std::runtime_error(path + ": needs dwell_ms > 0, noise_deg and blink_rate_hz");
        return s;
    }();
    return f;
}

inline const ScriptTarget kTargetA = script_fixture().a, kTargetB = script_fixture().b;

inline std::string scripted_config(int rate_hz = 500, const std::string& extra = "") {
    const ScriptFixture& f = script_fixture();
    return fmt::format(R"([udp]
port = 0

[[device]]
name = "scripted"
driver = "synthetic"
mode = "scripted"
rate_hz = {}
noise_deg = {}
blink_rate_hz = {}
script = [{{x = {}, y = {}, dwell_ms = {}}}, {{x = {}, y = {}, dwell_ms = {}}}]
{}
)",
                       rate_hz, f.noise_deg, f.blink_rate_hz, f.a.x, f.a.y, f.dwell_ms, f.b.x, f.b.y, f.dwell_ms, extra);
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

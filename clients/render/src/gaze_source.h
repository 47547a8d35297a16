// Where the renderer's gaze comes from: fixed, a script / recorded log, or
// the Fovea daemon through libfovea. Coordinates are normalized screen units
// as in fovea_protocol.h: [0,1], origin top-left, y down.
//
// Script / log format (text, one sample per line, '#' starts a comment):
//   t_s x_norm y_norm [raw_x raw_y] [F|S] [pupil=MM] [depth=M]
// t_s: seconds, non-decreasing. x/y: filtered gaze. raw_x/raw_y: raw gaze
// (defaults to the filtered value). F/S: fixation / saccade from here on (the
// renderer freezes focus during S). pupil= and depth= (vergence depth) feed
// the observer view and hold until changed. Between lines gaze is interpolated
// linearly; after the last line it holds. `--record FILE` writes this format.
#pragma once

#include <glm/glm.hpp>

#include <memory>
#include <string>
#include <vector>

namespace fovea::render {

struct GazeState {
    glm::vec2 filtered{0.5f, 0.5f};
    glm::vec2 raw{0.5f, 0.5f};
    bool valid = false;
    bool in_saccade = false;
    bool events_known = false;   // the source reports saccades (script S/F or daemon events)
    float concentration = -1.0f; // from the daemon's metrics stream, -1 when unknown
    float pupil_mm = -1.0f;      // mean pupil diameter of the valid eyes, -1 when unknown
    float vergence_m = -1.0f;    // vergence depth (gaze.3d), -1 when unknown
    int event_type = 0;          // current event (FOVEA_EVENT_* values), 0 when unknown
    // Gaze predicted for the frame's scan-out (daemon source with --predict):
    // focus, LOD and the gaze effects use it instead of `filtered` when set.
    glm::vec2 display{0.5f, 0.5f};
    bool display_predicted = false;
    glm::vec2 at_display() const { return display_predicted ? display : filtered; }
};

class GazeSource {
public:
    virtual ~GazeSource() = default;
    // Gaze at time t (seconds since the run started).
    virtual GazeState poll(double t_s) = 0;
    virtual std::string describe() const = 0;
};

struct ScriptSample {
    double t_s;
    glm::vec2 filtered, raw;
    int event; // 0 unknown, 1 fixation, 2 saccade
    float pupil_mm = -1.0f, vergence_m = -1.0f; // optional pupil=MM depth=M tokens
    int state = 0; // the F/S in force on this line (carried forward from the last mark)
};

// Parses a script; throws std::runtime_error "FILE:LINE: what" on bad input.
// At most 2,000,000 lines; coordinates must lie in [-1, 2].
std::vector<ScriptSample> parse_gaze_script(const std::string& text, const std::string& name);

// spec: "fixed:X,Y", "script:FILE" or "daemon". Throws on a bad spec.
std::unique_ptr<GazeSource> make_gaze_source(const std::string& spec);

// Linear interpolation in a parsed script (exposed for tests).
GazeState sample_script(const std::vector<ScriptSample>& s, double t_s);

} // namespace fovea::render

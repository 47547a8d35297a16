// Observer view (seed 000's "multi-display feature"): the subject's frame
// with overlays of current and recent eye behaviour, for a second display:
// scanpath (fading yellow), fixations (cyan circles, area ~ duration),
// filtered/raw gaze markers, a concentration bar (left), the focus
// distance bar (right, log scale 0.1..100 m) and a text panel (top left).
#pragma once

#include "eye_behaviour.h"
#include "gl_util.h"
#include "overlay.h"

#include <string>
#include <vector>

namespace fovea::render {

struct ObserverFrame {
    glm::vec2 filtered{0.5f}, raw{0.5f};
    bool valid = false, in_saccade = false;
    double concentration = 1.0;
    double focus_m = 1.0;
    double t_s = 0;
    int event_type = 0;       // FOVEA_EVENT_* from the source; 0: use the renderer's I-DT
    double pupil_mm = -1;     // -1: unknown
    double vergence_m = -1;   // -1: unknown
};

// The observer's text panel, one string per line (Pupil Capture style):
// time, gaze, event class and fixation duration, concentration, pupil,
// vergence depth and focus. Unknown values read "--".
std::vector<std::string> observer_lines(const ObserverFrame& f, const EyeBehaviour& eyes);

class ObserverView {
public:
    ObserverView(int width, int height);
    // Draws `subject` (a texture of any size) plus overlays into `target`
    // (bound framebuffer of width x height; 0 = window default framebuffer).
    void draw(const Texture2D& subject, GLuint target_fbo, int width, int height, const EyeBehaviour& eyes,
              const ObserverFrame& f);
    const Framebuffer& framebuffer() const { return fb_; }

private:
    Texture2D tex_;
    Framebuffer fb_;
    Overlay overlay_;
    Program blit_;
    FullscreenTriangle tri_;
};

// Subject-view markers (seed 000 Fig. 7): green crosshair = filtered, red cross = raw.
void add_gaze_markers(Overlay& o, glm::vec2 filtered, glm::vec2 raw, int width, int height);

} // namespace fovea::render

// Gaze effects of seed 000 on the finished frame, each on its own switch:
//  * exposure adaptation: the mean log luminance of the HDR scene in a disk
//    around the gaze point (--exposure-disk, 2 deg) is adapted with a time
//    constant (--exposure-tau) and sets the exposure E = key / L_adapted,
//    clamped to [1/8, 8], applied to the scene before depth of field: looking
//    into a dark corner brightens the frame, looking at the window darkens it.
//  * after-images: a retinal adaptation image A (quarter resolution, in
//    retinal coordinates: screen position minus gaze) is a leaky integral of
//    what the eye sees, A += (R - A)(1 - e^(-dt/tau)), R the current retinal
//    image at the same resolution. The frame shows I + s (R - A): a still gaze on a still scene changes nothing (A = I);
//    after a saccade the last fixations' images appear as negative ghosts
//    that move with the eye and fade with tau.
#pragma once

#include "gl_util.h"

#include <glm/glm.hpp>

namespace fovea::render {

struct GazeEffectSettings {
    bool exposure = false;
    double exposure_tau_s = 0.4;
    double exposure_disk_deg = 2.0;
    double exposure_key = 0.4;     // display value the adapted luminance is mapped to
    bool afterimages = false;
    double afterimage_tau_s = 1.0;
    double afterimage_strength = 0.6;
};

// Exposure adaptation in log luminance (tested on its own).
class ExposureFilter {
public:
    explicit ExposureFilter(double tau_s) : tau_(tau_s) {}
    // Luminance measured around the gaze; dt since the last update (the first call adopts it).
    double update(double luminance, double dt_s);
    double exposure(double key) const;
    double adapted() const;

private:
    double tau_;
    double log_l_ = 0;
    bool started_ = false;
};

class GazeEffects {
public:
    GazeEffects(int width, int height, const GazeEffectSettings& s);
    bool any() const { return s_.exposure || s_.afterimages; }
    // Exposure: meters the scene's HDR colour (before depth of field and
    // clamping) around the gaze and returns the adapted exposure to scale it
    // by (1 when exposure adaptation is off).
    double update_exposure(const Texture2D& hdr_scene, glm::vec2 gaze, double dt_s, double ppd);
    // After-images: reads `frame` (what the subject sees), writes the result
    // back into `frame_fb` (nothing when after-images are off). gaze in
    // normalized screen units.
    void apply_afterimages(const Texture2D& frame, const Framebuffer& frame_fb, glm::vec2 gaze, double dt_s);
    double exposure() const { return exposure_; }
    double measured_luminance() const { return measured_; }

private:
    double measure(const Texture2D& frame, glm::vec2 gaze, double radius_px);
    GazeEffectSettings s_;
    int w_, h_;
    ExposureFilter filter_;
    double exposure_ = 1.0, measured_ = 0;
    bool first_exposure_ = true, first_retina_ = true;
    Texture2D lum_, out_;
    Framebuffer lum_fb_, out_fb_;
    Texture2D retina_[2], current_;
    Framebuffer retina_fb_[2];
    int cur_ = 0;
    Program lum_prog_, adapt_prog_, apply_prog_;
    FullscreenTriangle tri_;
};

} // namespace fovea::render

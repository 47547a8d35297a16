// Chroma keying for the self view (seed 001: users see themselves through a
// forward camera keyed against a blue drape).
//
// Matte: distance in rg-chromaticity, (r, g) / (r + g + b), from the drape's
// chromaticity -- brightness-invariant, so the folds and the light falloff
// of a drape do not leak into the matte. Soft matte: alpha rises linearly
// from t0 to t1 (a mixed edge pixel's chromaticity distance grows with its
// coverage, faster for a person brighter than the drape). Spill suppression: the key channel is
// limited to the larger of the other two (blue: b <= max(r, g)), which
// removes light bounced off the drape onto the user's edges.
#pragma once

#include "image.h"

#include <glm/glm.hpp>

#include <vector>

namespace fovea::render {

enum class KeyColour { Blue, Green };

struct KeyParams {
    KeyColour key = KeyColour::Blue;
    glm::vec3 drape{0.10f, 0.20f, 0.75f}; // drape colour (display values)
    float t0 = 0.03f, t1 = 0.30f;         // linear matte ramp in chromaticity distance
};

KeyParams default_key(KeyColour k);

// A generated camera frame with its truth: a person (head, neck, torso,
// arms) in front of a lit, folded drape, antialiased edges, and drape light
// spilled onto the person's rim. `t_s` sways the person (a test sequence).
struct SyntheticKeyFrame {
    Image frame;             // what the camera sees
    Image foreground;        // the person's own colour, without spill
    std::vector<float> alpha; // true coverage
    std::vector<float> rim;   // weight of the drape light spilled onto the person (1 at the edge)
};
SyntheticKeyFrame make_key_test_frame(int w, int h, double t_s, KeyColour key);

// GLSL of the keyer (sampler u_video, uniforms u_drape_chroma, u_t0, u_t1,
// u_key_channel); writes premultiplied RGBA.
extern const char* const kChromaKeyFs;

// Matte error and spill of a keyed image (premultiplied RGBA, top row first)
// against the truth.
struct KeyQuality {
    double matte_mae = 0;      // mean |alpha - truth| over the frame
    double edge_mae = 0;       // ... over pixels with 0.02 < truth < 0.98
    double spill_in = 0;       // mean visible spill (key channel above the other two, beyond the truth's) on the person's rim, input
    double spill_out = 0;      // ... after keying (unpremultiplied)
    double colour_mae = 0;     // mean |rgb - truth foreground| where truth alpha > 0.98
};
KeyQuality key_quality(const std::vector<float>& rgba, const SyntheticKeyFrame& truth, KeyColour key);

} // namespace fovea::render

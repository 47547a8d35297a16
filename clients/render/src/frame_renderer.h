// One frame of the renderer: scene into an FBO (colour + depth), focus from
// the depth under the filtered gaze, depth of field into the output target,
// feedback markers on top.
#pragma once

#include "camera.h"
#include "dof.h"
#include "gl_util.h"
#include "scene.h"

#include <glm/glm.hpp>

namespace fovea::render {

class FrameRenderer {
public:
    FrameRenderer(int width, int height);
    int width() const { return w_; }
    int height() const { return h_; }

    void draw_scene(Scene& scene, const Camera& cam);
    // Median linear depth in a disk of `radius_deg` around the gaze point
    // (x right, y down, [0,1]) of the last draw_scene; far plane when off-screen.
    double focus_target(const Camera& cam, glm::vec2 gaze_norm, double radius_deg);
    DofStats apply_dof(const Camera& cam, const Lens& lens, double focus_m, const DofSettings& s);
    // Multiplies the scene colour (HDR, before depth of field) by `e`.
    void scale_scene(float e);
    const Texture2D& scene_colour() const { return colour_; }
    // Output without depth of field (pinhole image).
    void copy_scene_to_output();

    const Framebuffer& output() const { return out_fb_; }
    const Texture2D& output_texture() const { return out_; }
    const Framebuffer& scene_fb() const { return scene_fb_; }
    // Pixels per degree of visual angle at the image centre.
    double px_per_deg(const Camera& cam) const;

private:
    int w_, h_;
    Texture2D colour_, depth_;
    Framebuffer scene_fb_;
    Texture2D out_;
    Framebuffer out_fb_;
    DofRenderer dof_;
    Program copy_, scale_;
    Texture2D scaled_;
    Framebuffer scaled_fb_;
    FullscreenTriangle tri_;
    std::vector<float> depth_buf_;
};

} // namespace fovea::render

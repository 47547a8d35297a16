#include "frame_renderer.h"

#include "dof_math.h"

#include <algorithm>
#include <cmath>

namespace fovea::render {

namespace {

const char* const kCopyFs = R"(#version 330 core
uniform sampler2D u_src;
out vec4 frag;
void main() { frag = vec4(texelFetch(u_src, ivec2(gl_FragCoord.xy), 0).rgb, 1.0); }
)";

const char* const kScaleFs = R"(#version 330 core
uniform sampler2D u_src;
uniform float u_scale;
out vec4 frag;
void main() { frag = vec4(texelFetch(u_src, ivec2(gl_FragCoord.xy), 0).rgb * u_scale, 1.0); }
)";

} // namespace

FrameRenderer::FrameRenderer(int w, int h)
    : w_(w), h_(h), colour_(w, h, GL_RGBA16F, GL_LINEAR, true), depth_(w, h, GL_DEPTH_COMPONENT32F, GL_NEAREST),
      scene_fb_(&colour_, nullptr, &depth_), out_(w, h, GL_RGBA8), out_fb_(&out_, nullptr, nullptr),
      dof_(w, h), copy_(make_program(kFullscreenVs, kCopyFs, "frame.copy")),
      scale_(make_program(kFullscreenVs, kScaleFs, "frame.scale")) {}

void FrameRenderer::scale_scene(float e) {
    if (!scaled_.id()) {
        scaled_ = Texture2D(w_, h_, GL_RGBA16F, GL_NEAREST);
        scaled_fb_ = Framebuffer(&scaled_, nullptr, nullptr);
    }
    scaled_fb_.bind();
    glUseProgram(scale_.id());
    colour_.bind(0);
    glUniform1i(uniform(scale_, "u_src"), 0);
    glUniform1f(uniform(scale_, "u_scale"), e);
    tri_.draw();
    glBindFramebuffer(GL_READ_FRAMEBUFFER, scaled_fb_.id());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, scene_fb_.id());
    glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl_check("scale_scene");
}

void FrameRenderer::draw_scene(Scene& scene, const Camera& cam) {
    scene_fb_.bind();
    const glm::vec3 bg = scene.clear_colour();
    glClearColor(bg.r, bg.g, bg.b, 1);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    scene.draw(cam.view(), cam.projection(), cam.position);
    glDisable(GL_DEPTH_TEST);
    gl_check("draw_scene");
}

double FrameRenderer::px_per_deg(const Camera& cam) const {
    return h_ / (2.0 * std::tan(cam.fovy_rad / 2)) * std::tan(3.14159265358979323846 / 180.0);
}

double FrameRenderer::focus_target(const Camera& cam, glm::vec2 g, double radius_deg) {
    const double r = std::max(1.0, radius_deg * px_per_deg(cam));
    const double cx = g.x * w_, cy = (1.0 - g.y) * h_; // GL rows go up
    const int x0 = std::clamp(static_cast<int>(std::floor(cx - r)), 0, w_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::ceil(cx + r)), 0, w_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor(cy - r)), 0, h_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::ceil(cy + r)), 0, h_ - 1);
    const int rw = x1 - x0 + 1, rh = y1 - y0 + 1;
    depth_buf_.resize(static_cast<size_t>(rw) * rh);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, scene_fb_.id());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(x0, y0, rw, rh, GL_DEPTH_COMPONENT, GL_FLOAT, depth_buf_.data());
    gl_check("focus depth readback");
    int n = 0;
    for (int y = 0; y < rh; ++y)
        for (int x = 0; x < rw; ++x) {
            const double dx = x0 + x + 0.5 - cx, dy = y0 + y + 0.5 - cy;
            if (dx * dx + dy * dy <= r * r) depth_buf_[n++] = cam.linear_depth(depth_buf_[static_cast<size_t>(y) * rw + x]);
        }
    return robust_focus_depth(depth_buf_.data(), n, cam.far_m);
}

DofStats FrameRenderer::apply_dof(const Camera& cam, const Lens& lens, double focus_m, const DofSettings& s) {
    return dof_.apply(colour_, depth_, out_fb_, cam.near_m, cam.far_m, cam.fovy_rad, lens, focus_m, s);
}

void FrameRenderer::copy_scene_to_output() {
    out_fb_.bind();
    glUseProgram(copy_.id());
    colour_.bind(0);
    glUniform1i(uniform(copy_, "u_src"), 0);
    tri_.draw();
}

} // namespace fovea::render

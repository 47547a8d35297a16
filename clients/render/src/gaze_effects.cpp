#include "gaze_effects.h"

#include <algorithm>
#include <cmath>

namespace fovea::render {

namespace {

// Mean log luminance over a Vogel disk of 64 taps around the gaze point.
const char* const kLumFs = R"(#version 330 core
uniform sampler2D u_frame;
uniform vec2 u_centre;   // px, GL orientation (y up)
uniform float u_radius;  // px
out vec4 frag;
void main() {
    vec2 size = vec2(textureSize(u_frame, 0));
    float s = 0.0;
    for (int i = 0; i < 64; ++i) {
        float r = u_radius * sqrt((float(i) + 0.5) / 64.0), a = float(i) * 2.39996323;
        vec2 p = clamp(u_centre + r * vec2(cos(a), sin(a)), vec2(0.5), size - 0.5);
        vec3 c = texture(u_frame, p / size).rgb;
        s += log(max(dot(c, vec3(0.2126, 0.7152, 0.0722)), 1e-3));
    }
    frag = vec4(s / 64.0, 0.0, 0.0, 1.0);
}
)";

// Retinal adaptation: texel uv covers retinal offsets [-1,1] screens
// around the gaze; off-screen parts keep their state.
const char* const kAdaptFs = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_frame, u_prev;
uniform vec2 u_gaze;     // uv of the gaze on screen (y up)
uniform float u_k;       // 1 - exp(-dt/tau)
layout(location = 0) out vec4 frag;    // adapted retina A
layout(location = 1) out vec4 current; // what the retina sees now, same filter
void main() {
    vec2 s = u_gaze + (uv * 2.0 - 1.0);
    vec4 prev = texture(u_prev, uv);
    if (any(lessThan(s, vec2(0.0))) || any(greaterThan(s, vec2(1.0)))) { frag = prev; current = prev; return; }
    vec2 t = 1.0 / vec2(textureSize(u_frame, 0));
    vec3 c = 0.25 * (texture(u_frame, s + t * vec2(-1, -1)).rgb + texture(u_frame, s + t * vec2(1, -1)).rgb +
                     texture(u_frame, s + t * vec2(-1, 1)).rgb + texture(u_frame, s + t * vec2(1, 1)).rgb);
    frag = vec4(mix(prev.rgb, c, u_k), 1.0);
    current = vec4(c, 1.0);
}
)";

const char* const kApplyFs = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_frame, u_retina, u_current;
uniform vec2 u_gaze;
uniform float u_strength;
out vec4 frag;
void main() {
    vec3 c = texelFetch(u_frame, ivec2(gl_FragCoord.xy), 0).rgb;
    // Compared at the retina's resolution, so a steady view gives exactly 0.
    vec2 r = (uv - u_gaze) * 0.5 + 0.5;
    c += u_strength * (texture(u_current, r).rgb - texture(u_retina, r).rgb);
    frag = vec4(clamp(c, 0.0, 1.0), 1.0);
}
)";

} // namespace

double ExposureFilter::update(double luminance, double dt) {
    const double l = std::log(std::max(luminance, 1e-3));
    if (!started_ || tau_ <= 0) {
        log_l_ = l;
        started_ = true;
    } else {
        log_l_ += (l - log_l_) * (1.0 - std::exp(-std::max(dt, 0.0) / tau_));
    }
    return adapted();
}

double ExposureFilter::adapted() const { return std::exp(log_l_); }

double ExposureFilter::exposure(double key) const { return std::clamp(key / adapted(), 0.125, 8.0); }

GazeEffects::GazeEffects(int w, int h, const GazeEffectSettings& s)
    : s_(s), w_(w), h_(h), filter_(s.exposure_tau_s), lum_(1, 1, GL_R32F, GL_NEAREST), out_(w, h, GL_RGBA8),
      lum_fb_(&lum_, nullptr, nullptr), out_fb_(&out_, nullptr, nullptr),
      lum_prog_(make_program(kFullscreenVs, kLumFs, "effects.luminance")),
      adapt_prog_(make_program(kFullscreenVs, kAdaptFs, "effects.adapt")),
      apply_prog_(make_program(kFullscreenVs, kApplyFs, "effects.apply")) {
    for (int i = 0; i < 2; ++i) {
        retina_[i] = Texture2D(std::max(1, w / 2), std::max(1, h / 2), GL_RGBA16F);
    }
    current_ = Texture2D(std::max(1, w / 2), std::max(1, h / 2), GL_RGBA16F);
    for (int i = 0; i < 2; ++i) retina_fb_[i] = Framebuffer(&retina_[i], &current_, nullptr);
}

double GazeEffects::measure(const Texture2D& frame, glm::vec2 gaze, double radius_px) {
    lum_fb_.bind();
    glUseProgram(lum_prog_.id());
    frame.bind(0);
    glUniform1i(uniform(lum_prog_, "u_frame"), 0);
    glUniform2f(uniform(lum_prog_, "u_centre"), gaze.x * w_, (1.0f - gaze.y) * h_);
    glUniform1f(uniform(lum_prog_, "u_radius"), static_cast<float>(radius_px));
    tri_.draw();
    float v = 0;
    glReadPixels(0, 0, 1, 1, GL_RED, GL_FLOAT, &v);
    return std::exp(static_cast<double>(v));
}

double GazeEffects::update_exposure(const Texture2D& hdr, glm::vec2 gaze, double dt, double ppd) {
    if (!s_.exposure) return 1.0;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    measured_ = measure(hdr, gaze, std::max(1.0, s_.exposure_disk_deg * ppd));
    filter_.update(measured_, first_exposure_ ? 0.0 : dt);
    first_exposure_ = false;
    exposure_ = filter_.exposure(s_.exposure_key);
    return exposure_;
}

void GazeEffects::apply_afterimages(const Texture2D& frame, const Framebuffer& frame_fb, glm::vec2 gaze, double dt) {
    if (!s_.afterimages) return;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    const glm::vec2 g_uv(gaze.x, 1.0f - gaze.y);
    const int nxt = 1 - cur_;
    if (first_retina_) { // no history yet: start adapted to the retinal field seen now
        glClearColor(0, 0, 0, 1);
        retina_fb_[cur_].bind();
        glClear(GL_COLOR_BUFFER_BIT);
    }
    retina_fb_[nxt].bind();
    glUseProgram(adapt_prog_.id());
    frame.bind(0);
    retina_[cur_].bind(1);
    glUniform1i(uniform(adapt_prog_, "u_frame"), 0);
    glUniform1i(uniform(adapt_prog_, "u_prev"), 1);
    glUniform2f(uniform(adapt_prog_, "u_gaze"), g_uv.x, g_uv.y);
    const double k = first_retina_ || s_.afterimage_tau_s <= 0 ? 1.0 : 1.0 - std::exp(-std::max(dt, 0.0) / s_.afterimage_tau_s);
    glUniform1f(uniform(adapt_prog_, "u_k"), static_cast<float>(k));
    tri_.draw();
    cur_ = nxt;
    first_retina_ = false;
    out_fb_.bind();
    glUseProgram(apply_prog_.id());
    frame.bind(0);
    retina_[cur_].bind(1);
    current_.bind(2);
    glUniform1i(uniform(apply_prog_, "u_frame"), 0);
    glUniform1i(uniform(apply_prog_, "u_retina"), 1);
    glUniform1i(uniform(apply_prog_, "u_current"), 2);
    glUniform2f(uniform(apply_prog_, "u_gaze"), g_uv.x, g_uv.y);
    glUniform1f(uniform(apply_prog_, "u_strength"), static_cast<float>(s_.afterimage_strength));
    tri_.draw();
    glBindFramebuffer(GL_READ_FRAMEBUFFER, out_fb_.id());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, frame_fb.id());
    glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl_check("GazeEffects::apply_afterimages");
}

} // namespace fovea::render

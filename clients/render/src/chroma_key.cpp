#include "chroma_key.h"

#include <algorithm>
#include <cmath>

namespace fovea::render {

namespace {

float smooth01(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x * x * (3 - 2 * x);
}

// Signed distance (px, negative inside) of a rounded box and an ellipse.
float sd_round_box(glm::vec2 p, glm::vec2 c, glm::vec2 half, float r) {
    const glm::vec2 q = glm::abs(p - c) - half + glm::vec2(r);
    return glm::length(glm::max(q, glm::vec2(0))) + std::min(std::max(q.x, q.y), 0.0f) - r;
}
float sd_ellipse(glm::vec2 p, glm::vec2 c, glm::vec2 r) {
    const glm::vec2 q = (p - c) / r;
    const float k = glm::length(q);
    return (k - 1.0f) * std::min(r.x, r.y);
}

float key_excess(const float* c, KeyColour key) {
    return key == KeyColour::Blue ? std::max(0.0f, c[2] - std::max(c[0], c[1]))
                                  : std::max(0.0f, c[1] - std::max(c[0], c[2]));
}

} // namespace

KeyParams default_key(KeyColour k) {
    KeyParams p;
    p.key = k;
    p.drape = k == KeyColour::Blue ? glm::vec3(0.10f, 0.20f, 0.75f) : glm::vec3(0.15f, 0.70f, 0.20f);
    return p;
}

SyntheticKeyFrame make_key_test_frame(int w, int h, double t, KeyColour key) {
    SyntheticKeyFrame s{Image(w, h), Image(w, h), std::vector<float>(static_cast<size_t>(w) * h),
                        std::vector<float>(static_cast<size_t>(w) * h)};
    const glm::vec3 drape = default_key(key).drape;
    const float u = static_cast<float>(h) / 100.0f; // layout unit
    const float sway = static_cast<float>(6.0 * std::sin(t * 1.3)) * u;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::vec2 p(x + 0.5f, y + 0.5f);
            const float cx = w * 0.5f + sway * (1.0f - p.y / h); // sways from the hips
            // Person: the union of head, neck, torso and arms.
            const float head = sd_ellipse(p, {cx, 24 * u}, {10 * u, 13 * u});
            const float neck = sd_round_box(p, {cx, 38 * u}, {4 * u, 5 * u}, 1 * u);
            const float torso = sd_round_box(p, {cx, 72 * u}, {19 * u, 30 * u}, 7 * u);
            const float arms = sd_round_box(p, {cx, 70 * u}, {27 * u, 22 * u}, 6 * u);
            const float d = std::min({head, neck, torso, arms});
            const float a = smooth01(0.5f - d / 1.5f); // ~1.5 px antialiased edge
            // The person's own colour: skin, hair, a red shirt.
            glm::vec3 f(0.86f, 0.66f, 0.52f);
            if (head < 0 && p.y < 17 * u) f = {0.28f, 0.17f, 0.10f};
            if (std::min(torso, arms) < 0 && p.y > 44 * u) f = {0.72f, 0.24f, 0.20f};
            // Drape: folds (vertical sine) and light falloff towards the floor.
            const float fold = 0.85f + 0.15f * std::sin(p.x / (7 * u));
            const glm::vec3 b = drape * fold * (1.05f - 0.25f * p.y / h);
            // Drape light bouncing onto the person's rim (spill).
            const float rim = std::exp(std::min(d, 0.0f) / (3 * u));
            s.rim[static_cast<size_t>(y) * w + x] = rim;
            const glm::vec3 spilled = f + 0.6f * rim * (drape - glm::vec3(std::min({drape.r, drape.g, drape.b})));
            const glm::vec3 c = a * spilled + (1 - a) * b;
            float* o = s.frame.at(x, y);
            float* fg = s.foreground.at(x, y);
            for (int k = 0; k < 3; ++k) {
                o[k] = std::clamp(c[k], 0.0f, 1.0f);
                fg[k] = f[k];
            }
            s.alpha[static_cast<size_t>(y) * w + x] = a;
        }
    return s;
}

const char* const kChromaKeyFs = R"(#version 330 core
in vec2 uv;
uniform sampler2D u_video;
uniform vec2 u_drape_chroma; // (r, g) / (r + g + b) of the drape
uniform float u_t0, u_t1;
uniform int u_key_channel;   // 2 blue, 1 green
out vec4 frag;
void main() {
    vec3 c = texture(u_video, vec2(uv.x, 1.0 - uv.y)).rgb; // video rows run top to bottom
    float s = max(c.r + c.g + c.b, 1e-3);
    float d = length(c.rg / s - u_drape_chroma);
    float a = clamp((d - u_t0) / (u_t1 - u_t0), 0.0, 1.0);
    if (u_key_channel == 2) c.b = min(c.b, max(c.r, c.g));
    else c.g = min(c.g, max(c.r, c.b));
    frag = vec4(c * a, a);
}
)";

KeyQuality key_quality(const std::vector<float>& rgba, const SyntheticKeyFrame& t, KeyColour key) {
    KeyQuality q;
    const int w = t.frame.width, h = t.frame.height;
    size_t n_edge = 0, n_fg = 0, n_in = 0;
    double w_spill = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = static_cast<size_t>(y) * w + x;
            const float a_true = t.alpha[i], a = rgba[i * 4 + 3];
            const float err = std::abs(a - a_true);
            q.matte_mae += err;
            if (a_true > 0.02f && a_true < 0.98f) {
                q.edge_mae += err;
                ++n_edge;
            }
            if (a_true > 0.5f && t.rim[i] > 0.37f && a > 0.05f) { // the person's rim, unpremultiplied
                const float out[3] = {rgba[i * 4] / a, rgba[i * 4 + 1] / a, rgba[i * 4 + 2] / a};
                q.spill_in += key_excess(t.frame.at(x, y), key) - key_excess(t.foreground.at(x, y), key);
                q.spill_out += key_excess(out, key) - key_excess(t.foreground.at(x, y), key);
                w_spill += 1;
            }
            if (a_true > 0.98f && a > 0.05f) {
                for (int k = 0; k < 3; ++k) q.colour_mae += std::abs(rgba[i * 4 + k] / a - t.foreground.at(x, y)[k]) / 3;
                ++n_fg;
            }
            ++n_in;
        }
    q.matte_mae /= static_cast<double>(std::max<size_t>(n_in, 1));
    q.edge_mae /= static_cast<double>(std::max<size_t>(n_edge, 1));
    q.spill_in /= std::max(w_spill, 1.0);
    q.spill_out /= std::max(w_spill, 1.0);
    q.colour_mae /= static_cast<double>(std::max<size_t>(n_fg, 1));
    return q;
}

} // namespace fovea::render

#include "overlay.h"

#include "font5x7.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace fovea::render {

namespace {

const char* const kVs = R"(#version 330 core
layout(location = 0) in vec2 a_px;
layout(location = 1) in vec4 a_colour;
uniform vec2 u_size;
out vec4 v_colour;
void main() {
    v_colour = a_colour;
    gl_Position = vec4(a_px.x / u_size.x * 2.0 - 1.0, 1.0 - a_px.y / u_size.y * 2.0, 0.0, 1.0);
}
)";

const char* const kFs = R"(#version 330 core
in vec4 v_colour;
out vec4 frag;
void main() { frag = v_colour; }
)";

} // namespace

Overlay::Overlay() : prog_(make_program(kVs, kFs, "overlay")), vao_(make_vertex_array()), vbo_(make_buffer()) {
    glBindVertexArray(vao_.id());
    glBindBuffer(GL_ARRAY_BUFFER, vbo_.id());
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<void*>(offsetof(V, p)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<void*>(offsetof(V, c)));
    glBindVertexArray(0);
}

void Overlay::segment(glm::vec2 a, glm::vec2 b, float t, glm::vec4 c) {
    glm::vec2 d = b - a;
    const float len = glm::length(d);
    if (len <= 0) return;
    const glm::vec2 n = glm::vec2(-d.y, d.x) / len * (t / 2);
    for (const auto& p : {a - n, a + n, b + n, a - n, b + n, b - n}) verts_.push_back({p, c});
}

void Overlay::rect(glm::vec2 lo, glm::vec2 hi, glm::vec4 c) {
    for (const auto& p : {lo, glm::vec2(hi.x, lo.y), hi, lo, hi, glm::vec2(lo.x, hi.y)}) verts_.push_back({p, c});
}

void Overlay::circle(glm::vec2 c, float r, float t, glm::vec4 colour, int segments) {
    for (int i = 0; i < segments; ++i) {
        const float a0 = 6.2831853f * i / segments, a1 = 6.2831853f * (i + 1) / segments;
        segment(c + r * glm::vec2(std::cos(a0), std::sin(a0)), c + r * glm::vec2(std::cos(a1), std::sin(a1)), t, colour);
    }
}

void Overlay::crosshair(glm::vec2 c, float s, glm::vec4 colour) {
    const float gap = s * 0.3f, t = std::max(1.0f, s * 0.12f);
    segment(c + glm::vec2(-s, 0), c + glm::vec2(-gap, 0), t, colour);
    segment(c + glm::vec2(gap, 0), c + glm::vec2(s, 0), t, colour);
    segment(c + glm::vec2(0, -s), c + glm::vec2(0, -gap), t, colour);
    segment(c + glm::vec2(0, gap), c + glm::vec2(0, s), t, colour);
}

void Overlay::cross(glm::vec2 c, float s, glm::vec4 colour) {
    const float t = std::max(1.0f, s * 0.15f), d = s * 0.7f;
    segment(c + glm::vec2(-d, -d), c + glm::vec2(d, d), t, colour);
    segment(c + glm::vec2(-d, d), c + glm::vec2(d, -d), t, colour);
}

float Overlay::text(glm::vec2 pos, float scale, glm::vec4 colour, const std::string& s) {
    float x = pos.x, y = pos.y, widest = 0;
    for (char ch : s) {
        if (ch == '\n') {
            widest = std::max(widest, x - pos.x);
            x = pos.x;
            y += kLineAdvance * scale;
            continue;
        }
        const uint8_t* cols = glyph_columns(ch);
        for (int cx = 0; cx < kGlyphW; ++cx)
            for (int cy = 0; cy < kGlyphH; ++cy)
                if (cols[cx] >> cy & 1)
                    rect({x + cx * scale, y + cy * scale}, {x + (cx + 1) * scale, y + (cy + 1) * scale}, colour);
        x += kGlyphAdvance * scale;
    }
    return std::max(widest, x - pos.x);
}

void Overlay::flush(int width, int height) {
    if (verts_.empty()) return;
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(prog_.id());
    glUniform2f(uniform(prog_, "u_size"), static_cast<float>(width), static_cast<float>(height));
    glBindVertexArray(vao_.id());
    glBindBuffer(GL_ARRAY_BUFFER, vbo_.id());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts_.size() * sizeof(V)), verts_.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(verts_.size()));
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    verts_.clear();
    gl_check("Overlay::flush");
}

} // namespace fovea::render

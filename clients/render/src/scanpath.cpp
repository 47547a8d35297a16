#include "scanpath.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>

namespace fovea::render {

namespace {

// Unit sphere triangles (latitude-longitude) or line vertices, in model
// space; spheres shade with a headlight so the centre shows the pure colour.
const char* const kVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_view, u_proj;
uniform vec3 u_centre;
uniform float u_radius; // 0: a_pos is a world point (lines)
out vec3 v_normal;
out vec3 v_world;
void main() {
    vec3 w = u_radius > 0.0 ? u_centre + u_radius * a_pos : a_pos;
    v_normal = a_pos;
    v_world = w;
    gl_Position = u_proj * u_view * vec4(w, 1.0);
}
)";

const char* const kFs = R"(#version 330 core
in vec3 v_normal;
in vec3 v_world;
uniform vec3 u_colour;
uniform vec3 u_eye;
uniform int u_shaded;
out vec4 frag;
void main() {
    float k = 1.0;
    if (u_shaded == 1) k = 0.35 + 0.65 * max(dot(normalize(v_normal), normalize(u_eye - v_world)), 0.0);
    frag = vec4(u_colour * k, 1.0);
}
)";

std::vector<glm::vec3> unit_sphere(int stacks, int slices) {
    std::vector<glm::vec3> v;
    auto at = [&](int i, int j) {
        const float th = float(M_PI) * float(i) / float(stacks), ph = 2.0f * float(M_PI) * float(j) / float(slices);
        return glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
    };
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const glm::vec3 a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
            v.insert(v.end(), {a, b, c, a, c, d});
        }
    return v;
}

void upload(const VertexArray& vao, const Buffer& vbo, const std::vector<glm::vec3>& v) {
    glBindVertexArray(vao.id());
    glBindBuffer(GL_ARRAY_BUFFER, vbo.id());
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(glm::vec3)), v.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindVertexArray(0);
}

} // namespace

float scanpath_radius_m(float duration_s, float longest_s) {
    const float f = longest_s > 0 ? std::sqrt(std::clamp(duration_s / longest_s, 0.0f, 1.0f)) : 1.0f;
    return 0.03f + 0.09f * f;
}

ScanpathOverlay::ScanpathOverlay(const ScanpathData& data)
    : prog_(make_program(kVs, kFs, "scanpath")), sphere_vao_(make_vertex_array()), lines_vao_(make_vertex_array()),
      sphere_vbo_(make_buffer()), lines_vbo_(make_buffer()) {
    float longest = 0;
    for (const auto& f : data.fixations) longest = std::max(longest, f.duration_s);
    for (const auto& f : data.fixations) spheres_.push_back({f.world, scanpath_radius_m(f.duration_s, longest)});
    const auto sphere = unit_sphere(12, 24);
    sphere_vertices_ = int(sphere.size());
    upload(sphere_vao_, sphere_vbo_, sphere);
    std::vector<glm::vec3> lines; // saccades, then the head path, as GL_LINES pairs
    for (size_t i = 1; i < data.fixations.size(); ++i)
        lines.insert(lines.end(), {data.fixations[i - 1].world, data.fixations[i].world});
    saccade_vertices_ = int(lines.size());
    for (size_t i = 1; i < data.head.size(); ++i) lines.insert(lines.end(), {data.head[i - 1], data.head[i]});
    head_vertices_ = int(lines.size()) - saccade_vertices_;
    upload(lines_vao_, lines_vbo_, lines);
    gl_check("scanpath overlay");
}

void ScanpathOverlay::draw(const Camera& cam) const {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glUseProgram(prog_.id());
    glUniformMatrix4fv(uniform(prog_, "u_view"), 1, GL_FALSE, glm::value_ptr(cam.view()));
    glUniformMatrix4fv(uniform(prog_, "u_proj"), 1, GL_FALSE, glm::value_ptr(cam.projection()));
    glUniform3fv(uniform(prog_, "u_eye"), 1, glm::value_ptr(cam.position));
    const GLint u_centre = uniform(prog_, "u_centre"), u_radius = uniform(prog_, "u_radius"),
                u_colour = uniform(prog_, "u_colour"), u_shaded = uniform(prog_, "u_shaded");
    glUniform1i(u_shaded, 0);
    glUniform1f(u_radius, 0.0f);
    glBindVertexArray(lines_vao_.id());
    glUniform3fv(u_colour, 1, glm::value_ptr(kScanpathSaccadeRgb));
    if (saccade_vertices_) glDrawArrays(GL_LINES, 0, saccade_vertices_);
    glUniform3fv(u_colour, 1, glm::value_ptr(kScanpathHeadRgb));
    if (head_vertices_) glDrawArrays(GL_LINES, saccade_vertices_, head_vertices_);
    glUniform1i(u_shaded, 1);
    glUniform3fv(u_colour, 1, glm::value_ptr(kScanpathFixationRgb));
    glBindVertexArray(sphere_vao_.id());
    for (const Sphere& s : spheres_) {
        glUniform3fv(u_centre, 1, glm::value_ptr(s.centre));
        glUniform1f(u_radius, s.radius);
        glDrawArrays(GL_TRIANGLES, 0, sphere_vertices_);
    }
    glBindVertexArray(0);
    glDisable(GL_DEPTH_TEST);
    gl_check("scanpath draw");
}

} // namespace fovea::render

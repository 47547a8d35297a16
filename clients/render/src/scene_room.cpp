#include "scene_room.h"

#include <glm/gtc/type_ptr.hpp>

#include <cstdint>

namespace fovea::render {

namespace {

// Materials (see the fragment shader): 0 floor planks, 1 wallpaper,
// 2 ceiling, 3 dark wood, 4-8 painted objects, 9 painting, 10 striped pole.
std::vector<MeshVertex> build_room() {
    MeshBuilder b;
    b.inward_box({-3.2f, 0.0f, -8.0f}, {3.2f, 3.0f, 1.5f}, 0, 1, 2);
    // Painting on the back wall.
    b.quad({-1.2f, 0.9f, -7.98f}, {1.2f, 0.9f, -7.98f}, {1.2f, 2.3f, -7.98f}, {-1.2f, 2.3f, -7.98f},
           {0, 0, 1}, 9);
    // Near occluders: a striped pole at 1 m and a box at 1.5 m.
    b.box({-0.45f, 0.0f, -1.05f}, {-0.33f, 3.0f, -0.95f}, 10);
    b.box({0.55f, 0.55f, -1.6f}, {0.95f, 0.95f, -1.4f}, 6);
    // Table with objects.
    b.box({0.3f, 0.70f, -4.5f}, {1.8f, 0.76f, -3.5f}, 3);
    for (float x : {0.35f, 1.7f})
        for (float z : {-4.45f, -3.6f}) b.box({x, 0.0f, z}, {x + 0.06f, 0.70f, z + 0.06f}, 3);
    b.box({0.5f, 0.76f, -4.2f}, {0.8f, 1.06f, -3.9f}, 4);
    b.box({1.1f, 0.76f, -4.0f}, {1.3f, 1.26f, -3.8f}, 5);
    // Bookshelf along the left wall, books of pseudo-random size and colour.
    b.box({-3.2f, 0.0f, -7.0f}, {-2.8f, 2.2f, -6.95f}, 3);
    b.box({-3.2f, 0.0f, -2.05f}, {-2.8f, 2.2f, -2.0f}, 3);
    uint32_t seed = 12345;
    auto rnd = [&seed]() {
        seed = seed * 1664525u + 1013904223u;
        return static_cast<float>(seed >> 8) / 16777216.0f;
    };
    for (float y : {0.0f, 0.55f, 1.1f, 1.65f}) {
        b.box({-3.2f, y, -6.95f}, {-2.8f, y + 0.03f, -2.05f}, 3);
        for (float z = -6.9f; z < -2.15f;) {
            const float w = 0.04f + 0.05f * rnd(), hgt = 0.3f + 0.18f * rnd();
            b.box({-3.15f, y + 0.03f, z}, {-2.85f, y + 0.03f + hgt, z + w}, 4.0f + static_cast<float>(static_cast<int>(rnd() * 5)));
            z += w + 0.005f;
        }
    }
    // Pillars and floor crates at several depths.
    b.box({-2.35f, 0.0f, -6.15f}, {-2.05f, 3.0f, -5.85f}, 3);
    b.box({2.05f, 0.0f, -6.15f}, {2.35f, 3.0f, -5.85f}, 3);
    b.box({-1.6f, 0.0f, -2.8f}, {-1.1f, 0.5f, -2.3f}, 7);
    b.box({1.9f, 0.0f, -5.6f}, {2.6f, 0.7f, -4.9f}, 8);
    b.box({-0.9f, 0.0f, -6.4f}, {-0.3f, 0.45f, -5.8f}, 5);
    return b.vertices();
}

const char* const kVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_material;
uniform mat4 u_view, u_proj;
out vec3 v_world;
out vec3 v_normal;
flat out int v_material;
void main() {
    v_world = a_pos;
    v_normal = a_normal;
    v_material = int(a_material + 0.5);
    gl_Position = u_proj * u_view * vec4(a_pos, 1.0);
}
)";

const char* const kFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
flat in int v_material;
uniform vec3 u_eye;
out vec4 frag;
float hash(vec2 p) { return fract(sin(dot(p, vec2(127.1, 311.7))) * 43758.5453); }
vec3 palette(int i) {
    if (i == 4) return vec3(0.75, 0.22, 0.18);
    if (i == 5) return vec3(0.20, 0.45, 0.75);
    if (i == 6) return vec3(0.85, 0.70, 0.20);
    if (i == 7) return vec3(0.25, 0.62, 0.30);
    return vec3(0.55, 0.35, 0.65);
}
vec3 albedo(vec3 p, vec3 n) {
    if (v_material == 0) { // floor planks along z
        float plank = floor(p.x / 0.2);
        float grain = 0.5 + 0.5 * sin(p.z * 40.0 + hash(vec2(plank, 1.0)) * 30.0);
        float seam = step(0.012, fract(p.x / 0.2) * 0.2);
        vec3 c = mix(vec3(0.45, 0.28, 0.14), vec3(0.62, 0.42, 0.22), 0.6 * hash(vec2(plank, 7.0)) + 0.4 * grain);
        return c * mix(0.35, 1.0, seam);
    }
    if (v_material == 1) { // wallpaper: stripes with small diamonds
        vec2 q = abs(n.z) > 0.5 ? p.xy : p.zy;
        float stripe = step(0.5, fract(q.x / 0.25));
        vec2 d = abs(fract(q * 8.0) - 0.5);
        float diamond = step(d.x + d.y, 0.22);
        return mix(vec3(0.70, 0.66, 0.55), vec3(0.58, 0.62, 0.52), stripe) * (1.0 - 0.25 * diamond);
    }
    if (v_material == 2) return vec3(0.85);
    if (v_material == 3) return vec3(0.30, 0.18, 0.10) * (0.85 + 0.15 * sin(p.y * 60.0 + p.x * 9.0));
    if (v_material == 9) { // painting: concentric rings and a checker, high contrast
        vec2 q = p.xy - vec2(0.0, 1.6);
        float rings = step(0.5, fract(length(q) * 6.0));
        float checker = mod(floor(q.x * 10.0) + floor(q.y * 10.0), 2.0);
        return mix(vec3(0.1, 0.1, 0.35), vec3(0.95, 0.8, 0.2), rings) * (0.6 + 0.4 * checker);
    }
    if (v_material == 10) return mix(vec3(0.9), vec3(0.8, 0.1, 0.1), step(0.5, fract(p.y * 5.0)));
    float checker = mod(floor(p.x * 10.0) + floor(p.y * 10.0) + floor(p.z * 10.0), 2.0);
    return palette(v_material) * (0.8 + 0.2 * checker);
}
void main() {
    vec3 n = normalize(v_normal);
    vec3 light = vec3(0.0, 2.8, -3.5);
    vec3 l = light - v_world;
    float dist = length(l);
    l /= dist;
    float diffuse = max(dot(n, l), 0.0) * 7.0 / (1.0 + dist * dist);
    vec3 h = normalize(l + normalize(u_eye - v_world));
    float spec = pow(max(dot(n, h), 0.0), 40.0) * 0.15;
    float ambient = 0.25 + 0.1 * n.y;
    vec3 c = albedo(v_world, n) * (ambient + diffuse) + spec;
    frag = vec4(clamp(c, 0.0, 1.0), 1.0);
}
)";

} // namespace

RoomScene::RoomScene()
    : mesh_(std::make_unique<StaticMesh>(build_room())), prog_(make_program(kVs, kFs, "room")) {
    u_view_ = uniform(prog_, "u_view");
    u_proj_ = uniform(prog_, "u_proj");
    u_eye_ = uniform(prog_, "u_eye");
}

Camera RoomScene::camera_at(double /*t_s*/, float aspect) const {
    Camera c;
    c.position = {0.0f, 1.5f, 0.8f};
    c.pitch_rad = -0.10f;
    c.near_m = 0.1f;
    c.far_m = 30.0f;
    c.aspect = aspect;
    return c;
}

void RoomScene::draw(const glm::mat4& view, const glm::mat4& proj, const glm::vec3& eye) {
    glUseProgram(prog_.id());
    glUniformMatrix4fv(u_view_, 1, GL_FALSE, glm::value_ptr(view));
    glUniformMatrix4fv(u_proj_, 1, GL_FALSE, glm::value_ptr(proj));
    glUniform3fv(u_eye_, 1, glm::value_ptr(eye));
    mesh_->draw();
}

} // namespace fovea::render

#include "scene_room.h"

#include <glm/gtc/type_ptr.hpp>

#include "radiosity.h"
#include "self_view.h"

#include <glm/gtc/matrix_transform.hpp>

#include <chrono>
#include <cstdint>

namespace fovea::render {

namespace {

const glm::vec3 kEnvCentre{0.0f, 1.3f, -4.0f}; // the environment probe, mid-room

// Materials (see the fragment shader): 0 floor planks, 1 wallpaper,
// 2 ceiling, 3 dark wood, 4-8 painted objects, 9 painting, 10 striped pole,
// 11 the ceiling light panel, 12 a daylight window (emitters).
const glm::vec3 kPanelEmission{34.0f, 32.0f, 29.0f};
const glm::vec3 kWindowEmission{14.0f, 17.0f, 22.0f};

MeshBuilder build_room() {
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
            b.box({-3.15f, y + 0.03f, z}, {-2.85f, y + 0.03f + hgt, z + w},
                  4.0f + static_cast<float>(static_cast<int>(rnd() * 5)), false);
            z += w + 0.005f;
        }
    }
    // Pillars and floor crates at several depths.
    b.box({-2.35f, 0.0f, -6.15f}, {-2.05f, 3.0f, -5.85f}, 3);
    b.box({2.05f, 0.0f, -6.15f}, {2.35f, 3.0f, -5.85f}, 3);
    b.box({-1.6f, 0.0f, -2.8f}, {-1.1f, 0.5f, -2.3f}, 7);
    b.box({1.9f, 0.0f, -5.6f}, {2.6f, 0.7f, -4.9f}, 8);
    b.box({-0.9f, 0.0f, -6.4f}, {-0.3f, 0.45f, -5.8f}, 5);
    // The ceiling light panel (the radiosity emitter), just below the ceiling.
    b.quad({-0.6f, 2.99f, -4.2f}, {-0.6f, 2.99f, -2.8f}, {0.6f, 2.99f, -2.8f}, {0.6f, 2.99f, -4.2f}, {0, -1, 0}, 11);
    // A daylight window in the back wall (second emitter; the glints' bright source).
    b.quad({1.45f, 0.9f, -7.97f}, {2.95f, 0.9f, -7.97f}, {2.95f, 2.3f, -7.97f}, {1.45f, 2.3f, -7.97f}, {0, 0, 1}, 12);
    return b;
}

// Mean reflectance of each material's procedural texture, and the panel's emission.
RadScene room_radiosity_scene(const MeshBuilder& b) {
    RadScene r;
    r.quads = b.quads();
    r.occluders = b.occluders();
    r.reflectance = {{0.50f, 0.33f, 0.17f}, {0.64f, 0.64f, 0.535f}, {0.85f, 0.85f, 0.85f}, {0.30f, 0.18f, 0.10f},
                     {0.68f, 0.20f, 0.16f}, {0.18f, 0.41f, 0.68f}, {0.77f, 0.63f, 0.18f}, {0.23f, 0.56f, 0.27f},
                     {0.50f, 0.32f, 0.59f}, {0.45f, 0.42f, 0.30f}, {0.85f, 0.50f, 0.50f}, {0.80f, 0.80f, 0.80f},
                     {0.10f, 0.10f, 0.10f}};
    r.emission.assign(13, glm::vec3(0));
    r.emission[11] = kPanelEmission;
    r.emission[12] = kWindowEmission;
    return r;
}

const char* const kVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_material;
layout(location = 3) in vec3 a_irradiance;
uniform mat4 u_view, u_proj;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_irr;
flat out int v_material;
void main() {
    v_world = a_pos;
    v_irr = a_irradiance;
    v_normal = a_normal;
    v_material = int(a_material + 0.5);
    gl_Position = u_proj * u_view * vec4(a_pos, 1.0);
}
)";

const char* const kFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec3 v_irr;
flat in int v_material;
uniform vec3 u_eye;
uniform int u_radiosity;      // 1: baked irradiance; 0: point light + constant ambient
uniform int u_glints;         // 1: glossy materials reflect the environment map
uniform samplerCube u_env;
uniform vec3 u_env_centre, u_room_lo, u_room_hi;
out vec4 frag;
// Glossiness (Fresnel f0 scale) and blur (mip level) of each material.
float gloss(int m) {
    if (m == 0) return 1.0;              // varnished floor
    if (m == 3) return 0.7;              // polished wood
    if (m >= 4 && m <= 8) return 0.8;    // painted objects
    if (m == 9) return 0.6;              // varnished painting
    if (m == 10) return 0.8;
    return 0.0;
}
// Box-projected reflection: where the reflected ray leaves the room, seen from the probe.
vec3 env_dir(vec3 p, vec3 r) {
    vec3 t1 = (u_room_hi - p) / r, t2 = (u_room_lo - p) / r;
    vec3 tm = max(t1, t2);
    float t = min(min(tm.x, tm.y), tm.z);
    return p + r * t - u_env_centre;
}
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
    if (v_material == 11) { frag = vec4(3.0, 2.85, 2.6, 1.0); return; } // light panel (HDR)
    if (v_material == 12) { // daylight window with mullions
        vec2 w = fract((v_world.xy - vec2(1.45, 0.9)) / vec2(0.75, 0.7));
        float bar = step(0.04, w.x) * step(w.x, 0.96) * step(0.04, w.y) * step(w.y, 0.96);
        frag = vec4(mix(vec3(0.25, 0.2, 0.15), vec3(2.2, 2.5, 3.0), bar), 1.0);
        return;
    }
    vec3 v = normalize(u_eye - v_world);
    vec3 glint = vec3(0.0);
    if (u_glints == 1 && gloss(v_material) > 0.0) {
        float f = 0.04 + 0.96 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
        vec3 r = reflect(-v, n);
        glint = gloss(v_material) * f * textureLod(u_env, env_dir(v_world, r), v_material == 0 ? 1.0 : 0.5).rgb;
    }
    if (u_radiosity == 1) {
        frag = vec4(albedo(v_world, n) * v_irr + glint, 1.0);
        return;
    }
    vec3 light = vec3(0.0, 2.8, -3.5);
    vec3 l = light - v_world;
    float dist = length(l);
    l /= dist;
    float diffuse = max(dot(n, l), 0.0) * 7.0 / (1.0 + dist * dist);
    vec3 h = normalize(l + normalize(u_eye - v_world));
    float spec = pow(max(dot(n, h), 0.0), 40.0) * 0.15;
    float ambient = 0.25 + 0.1 * n.y;
    vec3 c = albedo(v_world, n) * (ambient + diffuse) + (u_glints == 1 ? glint : vec3(spec));
    frag = vec4(clamp(c, 0.0, 1.0), 1.0);
}
)";

// The self view: a premultiplied keyed video on a quad standing on the floor.
const char* const kBillboardVs = R"(#version 330 core
uniform mat4 u_view, u_proj;
uniform vec3 u_origin, u_right, u_up; // bottom centre, half-width and full-height axes
out vec2 v_uv;
void main() {
    vec2 c = vec2((gl_VertexID == 1 || gl_VertexID == 2 || gl_VertexID == 4) ? 1.0 : 0.0,
                  (gl_VertexID == 2 || gl_VertexID == 4 || gl_VertexID == 5) ? 1.0 : 0.0);
    v_uv = c;
    vec3 p = u_origin + u_right * (c.x * 2.0 - 1.0) + u_up * c.y;
    gl_Position = u_proj * u_view * vec4(p, 1.0);
}
)";

const char* const kBillboardFs = R"(#version 330 core
in vec2 v_uv;
uniform sampler2D u_keyed;
out vec4 frag;
void main() {
    vec4 c = texture(u_keyed, v_uv);
    if (c.a < 0.02) discard;
    frag = c;
}
)";

} // namespace

RoomScene::RoomScene(const RoomOptions& o)
    : opt_(o), prog_(make_program(kVs, kFs, "room")),
      billboard_(make_program(kBillboardVs, kBillboardFs, "room.self_view")), billboard_vao_(make_vertex_array()) {
    const MeshBuilder b = build_room();
    if (o.radiosity) {
        const RadScene rs = room_radiosity_scene(b);
        rad_ = cached_radiosity(rs, RadSettings{}, o.cache_dir.empty() ? default_cache_dir() : o.cache_dir);
        mesh_ = std::make_unique<StaticMesh>(radiosity_mesh(rs, rad_));
    } else {
        mesh_ = std::make_unique<StaticMesh>(b.vertices());
    }
    u_view_ = uniform(prog_, "u_view");
    u_proj_ = uniform(prog_, "u_proj");
    u_eye_ = uniform(prog_, "u_eye");
    if (o.glints) bake_environment();
}

RoomScene::~RoomScene() {
    if (env_) glDeleteTextures(1, &env_);
}

void RoomScene::bake_environment() {
    const auto t0 = std::chrono::steady_clock::now();
    constexpr int kSize = 128;
    glGenTextures(1, &env_);
    glBindTexture(GL_TEXTURE_CUBE_MAP, env_);
    for (int f = 0; f < 6; ++f)
        glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGBA16F, kSize, kSize, 0, GL_RGBA, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTexParameteri(GL_TEXTURE_CUBE_MAP, w, GL_CLAMP_TO_EDGE);
    glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
    Texture2D depth(kSize, kSize, GL_DEPTH_COMPONENT32F, GL_NEAREST);
    GLuint fbo = 0;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth.id(), 0);
    const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    const glm::mat4 proj = glm::perspective(glm::radians(90.0f), 1.0f, 0.05f, 30.0f);
    const bool glints = opt_.glints;
    opt_.glints = false; // the probe sees the diffuse room
    glViewport(0, 0, kSize, kSize);
    glEnable(GL_DEPTH_TEST);
    for (int f = 0; f < 6; ++f) {
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, env_, 0);
        glClearColor(0, 0, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw(glm::lookAt(kEnvCentre, kEnvCentre + dirs[f], ups[f]), proj, kEnvCentre);
    }
    glDisable(GL_DEPTH_TEST);
    opt_.glints = glints;
    glBindTexture(GL_TEXTURE_CUBE_MAP, env_);
    glGenerateMipmap(GL_TEXTURE_CUBE_MAP);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo);
    glFinish();
    env_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    gl_check("room environment map");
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
    glUniform1i(uniform(prog_, "u_radiosity"), opt_.radiosity ? 1 : 0);
    glUniform1i(uniform(prog_, "u_glints"), opt_.glints && env_ ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_CUBE_MAP, env_);
    glUniform1i(uniform(prog_, "u_env"), 0);
    glUniform3fv(uniform(prog_, "u_env_centre"), 1, glm::value_ptr(kEnvCentre));
    glUniform3f(uniform(prog_, "u_room_lo"), -3.2f, 0.0f, -8.0f);
    glUniform3f(uniform(prog_, "u_room_hi"), 3.2f, 3.0f, 1.5f);
    mesh_->draw();
    if (self_view_ && self_view_->keyed().id()) {
        // Where the user stands: 1.75 m tall on the floor mid-room, facing the camera.
        const float hgt = 1.75f, half = 0.5f * hgt * self_view_->aspect();
        glEnable(GL_BLEND);
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); // premultiplied
        glUseProgram(billboard_.id());
        glUniformMatrix4fv(uniform(billboard_, "u_view"), 1, GL_FALSE, glm::value_ptr(view));
        glUniformMatrix4fv(uniform(billboard_, "u_proj"), 1, GL_FALSE, glm::value_ptr(proj));
        glUniform3f(uniform(billboard_, "u_origin"), -0.3f, 0.0f, -4.5f);
        glUniform3f(uniform(billboard_, "u_right"), half, 0.0f, 0.0f);
        glUniform3f(uniform(billboard_, "u_up"), 0.0f, hgt, 0.0f);
        self_view_->keyed().bind(0);
        glUniform1i(uniform(billboard_, "u_keyed"), 0);
        glBindVertexArray(billboard_vao_.id());
        glDrawArrays(GL_TRIANGLES, 0, 6);
        glBindVertexArray(0);
        glDisable(GL_BLEND);
    }
}

} // namespace fovea::render

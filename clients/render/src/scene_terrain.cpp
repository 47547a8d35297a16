#include "scene_terrain.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace fovea::render {

namespace {

// Mirrors vertex_morph() in lod.cpp.
const char* const kVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_morph;
layout(location = 2) in vec3 a_normal;
layout(location = 3) in vec3 a_morph_normal;
layout(location = 4) in vec2 a_ij;
layout(location = 5) in float a_skirt;
uniform float u_skirt_depth;
uniform mat4 u_view, u_proj;
uniform vec3 u_lod_eye, u_gaze;
uniform int u_mode;            // 0 full, 1 distance, 2 gaze
uniform int u_level, u_levels;
uniform float u_R[8];           // this block's ranges (interior vertices)
uniform float u_R_edge[32];     // W, E, S, N: max with the edge neighbour
uniform float u_R_corner[32];   // SW, SE, NW, NE: max over the blocks at the corner
uniform vec4 u_block;          // i0, j0, i1, j1 in level-0 grid units
uniform ivec4 u_edge;          // W, E, S, N: -1 none, else forced k
uniform ivec4 u_corner;        // SW, SE, NW, NE
uniform float u_reach;         // level-L quad diagonal, m
uniform float u_fovea, u_mar_slope, u_mar0, u_gain_max;
out vec3 v_world;
out vec3 v_normal;
float R(int set, int L) {
    return set < 0 ? u_R[L] : set < 4 ? u_R_edge[set * 8 + L] : u_R_corner[(set - 4) * 8 + L];
}
float lambda(float d, int set) {
    for (int L = 0; L + 1 < u_levels; ++L)
        if (d < R(set, L + 1)) return float(L) + (d - R(set, L)) / (R(set, L + 1) - R(set, L));
    return float(u_levels - 1);
}
float gain(float e) {
    if (u_mode != 2 || e <= u_fovea) return 1.0;
    return min((u_mar_slope * e + u_mar0) / (u_mar_slope * u_fovea + u_mar0), u_gain_max);
}
void main() {
    float k = 0.0;
    if (u_mode != 0) {
        bool w = a_ij.x == u_block.x, e = a_ij.x == u_block.z, s = a_ij.y == u_block.y, n = a_ij.y == u_block.w;
        int f = -1, set = -1;
        if ((w || e) && (s || n)) { set = 4 + (n ? 2 : 0) + (e ? 1 : 0); f = u_corner[set - 4]; }
        else if (w) { set = 0; f = u_edge.x; }
        else if (e) { set = 1; f = u_edge.y; }
        else if (s) { set = 2; f = u_edge.z; }
        else if (n) { set = 3; f = u_edge.w; }
        if (f >= 0) k = float(f);
        else {
            vec3 d = a_pos - u_lod_eye;
            float ecc = degrees(acos(clamp(dot(normalize(d), u_gaze), -1.0, 1.0)));
            float dist = max(length(d) - u_reach, 0.0); // see vertex_morph()
            k = clamp(lambda(dist * gain(ecc), set) - float(u_level), 0.0, 1.0);
        }
    }
    vec3 p = k >= 1.0 ? a_morph : a_pos + (a_morph - a_pos) * k;
    p.y -= a_skirt * u_skirt_depth;
    v_world = p;
    v_normal = normalize(mix(a_normal, a_morph_normal, k));
    gl_Position = u_proj * u_view * vec4(p, 1.0);
}
)";

const char* const kFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
uniform vec3 u_eye, u_sky, u_sun;
uniform float u_h_lo, u_h_hi;  // the tile's height range (world y)
uniform int u_wire;
uniform int u_level_f;
out vec4 frag;
float hash(vec2 p) { return fract(sin(dot(p, vec2(127.1, 311.7))) * 43758.5453); }
float noise(vec2 p) {
    vec2 i = floor(p), f = fract(p);
    f = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1, 0)), f.x), mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), f.x), f.y);
}
void main() {
    if (u_wire == 1) { // wire colour = level: 0 black, 1 blue, 2 green, 3 yellow, 4 red, 5 white
        vec3 c[6] = vec3[6](vec3(0.05), vec3(0.1, 0.3, 1.0), vec3(0.1, 0.8, 0.2), vec3(1.0, 0.9, 0.1),
                            vec3(1.0, 0.2, 0.1), vec3(1.0));
        frag = vec4(c[clamp(u_level_f, 0, 5)], 1.0);
        return;
    }
    vec3 n = normalize(v_normal);
    vec2 q = v_world.xz;
    float tex = 0.5 * noise(q * 0.02) + 0.25 * noise(q * 0.11) + 0.15 * noise(q * 0.6) + 0.1 * noise(q * 3.0);
    // Albedo by slope and height: bright dust settles on flat ground and on
    // the heights, dark basalt shows on steep slopes and in the lows.
    float slope = 1.0 - n.y;                          // 0 flat .. 1 vertical
    float height = clamp((v_world.y - u_h_lo) / max(u_h_hi - u_h_lo, 1.0), 0.0, 1.0);
    vec3 dust = mix(vec3(0.78, 0.50, 0.30), vec3(0.86, 0.58, 0.36), tex);
    vec3 rock = mix(vec3(0.30, 0.22, 0.17), vec3(0.38, 0.27, 0.20), tex);
    vec3 albedo = mix(dust, rock, smoothstep(0.06, 0.22, slope));
    albedo *= mix(0.72, 1.08, smoothstep(0.15, 0.85, height));
    // Low sun (10 deg) from the east, across the flight: grazing light turns
    // gentle slopes into strong shading (as in dawn aerial photographs); a sky
    // hemisphere term keeps the slopes turned away readable.
    float direct = max(dot(n, u_sun), 0.0);
    float sky = 0.10 + 0.12 * (0.5 + 0.5 * n.y);
    vec3 lit = albedo * (sky + 3.2 * direct * vec3(1.0, 0.93, 0.82));
    float dist = length(v_world - u_eye);
    float haze = 1.0 - exp(-dist / 6000.0);
    frag = vec4(mix(lit, u_sky, haze), 1.0);
}
)";

} // namespace

TerrainScene::TerrainScene(const Dem& dem, const LodParams& lod)
    : mesh_(build_terrain_mesh(dem)), lod_(lod), prog_(make_program(kVs, kFs, "terrain")) {
    gpu_.resize(static_cast<size_t>(mesh_.levels));
    const int nb = mesh_.blocks_per_side;
    for (int L = 0; L < mesh_.levels; ++L) {
        LevelGpu& g = gpu_[L];
        g.vao = make_vertex_array();
        g.vbo = make_buffer();
        g.ebo = make_buffer();
        glBindVertexArray(g.vao.id());
        glBindBuffer(GL_ARRAY_BUFFER, g.vbo.id());
        // Every vertex twice: surface (skirt 0) and skirt copy (skirt 1) at +count.
        struct GpuVertex {
            TerrainVertex v;
            float skirt;
        };
        const auto& src = mesh_.vertices[L];
        std::vector<GpuVertex> v;
        v.reserve(src.size() * 2);
        for (float sk : {0.0f, 1.0f})
            for (const auto& t : src) v.push_back({t, sk});
        const auto skirt_base = static_cast<uint32_t>(src.size());
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(GpuVertex)), v.data(), GL_STATIC_DRAW);
        const auto stride = static_cast<GLsizei>(sizeof(GpuVertex));
        const size_t offs[6] = {offsetof(TerrainVertex, pos), offsetof(TerrainVertex, morph),
                                offsetof(TerrainVertex, normal), offsetof(TerrainVertex, morph_normal),
                                offsetof(TerrainVertex, ij), offsetof(GpuVertex, skirt)};
        for (GLuint a = 0; a < 6; ++a) {
            glEnableVertexAttribArray(a);
            glVertexAttribPointer(a, a == 4 ? 2 : a == 5 ? 1 : 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offs[a]));
        }
        // Index lists per block, triangulated with the (i,j)-(i+1,j+1) diagonal like TerrainMesh::surface.
        const int q = mesh_.block >> L, nl = mesh_.n(L);
        std::vector<uint32_t> idx;
        idx.reserve(static_cast<size_t>(nb) * nb * q * q * 6);
        g.block_indices = q * q * 6 + 4 * q * 6;
        auto id = [&](int a, int b) { return static_cast<uint32_t>(b * (nl + 1) + a); };
        for (int by = 0; by < nb; ++by)
            for (int bx = 0; bx < nb; ++bx) {
                g.block_offset.push_back(idx.size() * sizeof(uint32_t));
                for (int j = by * q; j < (by + 1) * q; ++j)
                    for (int i = bx * q; i < (bx + 1) * q; ++i)
                        idx.insert(idx.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i, j + 1)});
                // Skirt: one quad below every edge segment of the block.
                auto skirt = [&](uint32_t a, uint32_t b) {
                    idx.insert(idx.end(), {a, b, b + skirt_base, a, b + skirt_base, a + skirt_base});
                };
                const int i0 = bx * q, i1 = (bx + 1) * q, j0 = by * q, j1 = (by + 1) * q;
                for (int t = 0; t < q; ++t) {
                    skirt(id(i0 + t, j0), id(i0 + t + 1, j0));
                    skirt(id(i0 + t, j1), id(i0 + t + 1, j1));
                    skirt(id(i0, j0 + t), id(i0, j0 + t + 1));
                    skirt(id(i1, j0 + t), id(i1, j0 + t + 1));
                }
            }
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo.id());
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(uint32_t)), idx.data(), GL_STATIC_DRAW);
        glBindVertexArray(0);
    }
    h_lo_ = 1e30f;
    h_hi_ = -1e30f;
    for (const auto& v : mesh_.vertices[0]) {
        h_lo_ = std::min(h_lo_, v.pos.y);
        h_hi_ = std::max(h_hi_, v.pos.y);
    }
    gl_check("TerrainScene upload");
}

float TerrainScene::ground_height(float x, float z) const {
    // The grid is nearly uniform in x/z: locate by the tile's extent.
    const glm::vec3 lo = mesh_.p(0, 0, 0), hi = mesh_.p(0, mesh_.n0, mesh_.n0);
    const double u = (x - lo.x) / (hi.x - lo.x) * mesh_.n0, v = (z - lo.z) / (hi.z - lo.z) * mesh_.n0;
    return mesh_.surface(0, u, v).y;
}

long TerrainScene::triangles_per_block(int level) const {
    const long q = mesh_.block >> level;
    return 2 * q * q + 8 * q;
}

Camera TerrainScene::camera_at(double t, float aspect) const {
    // Scripted flight: low pass along the tile, 40 m above ground, gentle turns.
    Camera c;
    c.aspect = aspect;
    c.near_m = 0.5f;
    c.far_m = 9000.0f;
    const glm::vec3 lo = mesh_.p(0, 0, 0), hi = mesh_.p(0, mesh_.n0, mesh_.n0);
    const float cx = (lo.x + hi.x) / 2, span = std::abs(hi.x - lo.x);
    const float z = lo.z + (hi.z - lo.z) * (0.08f + 0.02f * static_cast<float>(t)); // north at 1/50 tile per s
    const float x = cx + 0.12f * span * std::sin(static_cast<float>(t) * 0.35f);
    c.position = {x, std::max(ground_height(x, z), ground_height(x, z - 150.0f)) + 40.0f, z};
    c.yaw_rad = -0.25f * std::cos(static_cast<float>(t) * 0.35f);
    c.pitch_rad = -0.16f;
    return c;
}

void TerrainScene::prepare(const GazeView& view) { sel_ = select_lod(mesh_, view, lod_); }

void TerrainScene::draw(const glm::mat4& view, const glm::mat4& proj, const glm::vec3& eye) {
    if (sel_.blocks.empty()) return; // prepare() not called yet
    glUseProgram(prog_.id());
    glUniformMatrix4fv(uniform(prog_, "u_view"), 1, GL_FALSE, glm::value_ptr(view));
    glUniformMatrix4fv(uniform(prog_, "u_proj"), 1, GL_FALSE, glm::value_ptr(proj));
    glUniform3fv(uniform(prog_, "u_eye"), 1, glm::value_ptr(eye));
    glUniform3fv(uniform(prog_, "u_lod_eye"), 1, glm::value_ptr(sel_.eye));
    glUniform3fv(uniform(prog_, "u_gaze"), 1, glm::value_ptr(sel_.gaze_dir));
    const glm::vec3 sky = clear_colour();
    glUniform3fv(uniform(prog_, "u_sky"), 1, glm::value_ptr(sky));
    const glm::vec3 sun = glm::normalize(glm::vec3(0.95f, 0.17f, -0.10f)); // ~10 deg up, from the east: across the view
    glUniform3fv(uniform(prog_, "u_sun"), 1, glm::value_ptr(sun));
    glUniform1f(uniform(prog_, "u_h_lo"), h_lo_);
    glUniform1f(uniform(prog_, "u_h_hi"), h_hi_);
    glUniform1i(uniform(prog_, "u_mode"), static_cast<int>(sel_.mode));
    glUniform1i(uniform(prog_, "u_levels"), mesh_.levels);
    glUniform1f(uniform(prog_, "u_fovea"), static_cast<float>(sel_.acuity.fovea_deg));
    glUniform1f(uniform(prog_, "u_mar_slope"), static_cast<float>(sel_.acuity.mar_slope));
    glUniform1f(uniform(prog_, "u_mar0"), static_cast<float>(sel_.acuity.mar0_deg));
    glUniform1f(uniform(prog_, "u_gain_max"), static_cast<float>(std::ldexp(1.0, sel_.acuity.max_gaze_levels)));
    const GLint u_level = uniform(prog_, "u_level"), u_block = uniform(prog_, "u_block");
    const GLint u_edge = uniform(prog_, "u_edge"), u_corner = uniform(prog_, "u_corner");
    const GLint u_wire = uniform(prog_, "u_wire");
    const GLint u_R = uniform(prog_, "u_R"), u_R_edge = uniform(prog_, "u_R_edge"), u_R_corner = uniform(prog_, "u_R_corner");
    const int nb = mesh_.blocks_per_side;
    for (int pass = 0; pass < (wireframe_ ? 2 : 1); ++pass) {
        glUniform1i(u_wire, pass);
        if (pass == 1) {
            glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
            glEnable(GL_POLYGON_OFFSET_LINE);
            glPolygonOffset(-1.0f, -1.0f);
        }
        for (int L = 0; L < mesh_.levels; ++L) {
            glBindVertexArray(gpu_[L].vao.id());
            glUniform1i(u_level, L);
            glUniform1i(uniform(prog_, "u_level_f"), L);
            glUniform1f(uniform(prog_, "u_skirt_depth"), static_cast<float>(0.5 * sel_.spacing_m * (1 << L)));
            glUniform1f(uniform(prog_, "u_reach"), static_cast<float>(sel_.spacing_m * std::sqrt(2.0) * (1 << L)));
            for (int bi = 0; bi < nb * nb; ++bi) {
                const BlockLod& b = sel_.blocks[bi];
                if (!b.visible || b.level != L) continue;
                const float i0 = static_cast<float>((bi % nb) * mesh_.block), j0 = static_cast<float>((bi / nb) * mesh_.block);
                glUniform4f(u_block, i0, j0, i0 + mesh_.block, j0 + mesh_.block);
                // Ranges of shared vertices: same values as vertex_ranges() on the CPU.
                const float B = static_cast<float>(mesh_.block);
                const glm::vec2 edge_pt[4] = {{i0, j0 + 1}, {i0 + B, j0 + 1}, {i0 + 1, j0}, {i0 + 1, j0 + B}};
                const glm::vec2 corner_pt[4] = {{i0, j0}, {i0 + B, j0}, {i0, j0 + B}, {i0 + B, j0 + B}};
                float re[32], rc[32];
                for (int k = 0; k < 4; ++k) {
                    const Ranges a = vertex_ranges(sel_, mesh_, edge_pt[k]), c = vertex_ranges(sel_, mesh_, corner_pt[k]);
                    for (int L = 0; L < 8; ++L) {
                        re[k * 8 + L] = a[L];
                        rc[k * 8 + L] = c[L];
                    }
                }
                glUniform1fv(u_R, 8, b.R.data());
                glUniform1fv(u_R_edge, 32, re);
                glUniform1fv(u_R_corner, 32, rc);
                glUniform4i(u_edge, b.edge_force[0], b.edge_force[1], b.edge_force[2], b.edge_force[3]);
                glUniform4i(u_corner, b.corner_force[0], b.corner_force[1], b.corner_force[2], b.corner_force[3]);
                glDrawElements(GL_TRIANGLES, gpu_[L].block_indices, GL_UNSIGNED_INT,
                               reinterpret_cast<void*>(gpu_[L].block_offset[bi]));
            }
        }
        if (pass == 1) {
            glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
            glDisable(GL_POLYGON_OFFSET_LINE);
        }
    }
    glBindVertexArray(0);
}

} // namespace fovea::render

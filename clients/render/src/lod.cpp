#include "lod.h"

#include <algorithm>
#include <cmath>

namespace fovea::render {

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

double ecc_deg(glm::vec3 dir_to_point, glm::vec3 gaze) {
    const float len = glm::length(dir_to_point);
    if (len <= 0) return 0;
    return std::acos(std::clamp(glm::dot(dir_to_point / len, gaze), -1.0f, 1.0f)) * kDeg;
}

double gain_for(const LodSelection& s, double e) { return s.mode == LodMode::Gaze ? s.acuity.gain(e) : 1.0; }

// Frustum planes from a clip matrix (Gribb & Hartmann); a box is culled when
// it lies fully outside one plane.
bool box_visible(const glm::mat4& clip, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec4 r0 = glm::vec4(clip[0][0], clip[1][0], clip[2][0], clip[3][0]);
    const glm::vec4 r1 = glm::vec4(clip[0][1], clip[1][1], clip[2][1], clip[3][1]);
    const glm::vec4 r2 = glm::vec4(clip[0][2], clip[1][2], clip[2][2], clip[3][2]);
    const glm::vec4 r3 = glm::vec4(clip[0][3], clip[1][3], clip[2][3], clip[3][3]);
    const glm::vec4 planes[6] = {r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 + r2, r3 - r2};
    for (const auto& pl : planes) {
        const glm::vec3 pv(pl.x >= 0 ? hi.x : lo.x, pl.y >= 0 ? hi.y : lo.y, pl.z >= 0 ? hi.z : lo.z);
        if (pl.x * pv.x + pl.y * pv.y + pl.z * pv.z + pl.w < 0) return false;
    }
    return true;
}

} // namespace

double AcuityModel::gain(double e) const {
    if (e <= fovea_deg) return 1.0;
    const double g = (mar_slope * e + mar0_deg) / (mar_slope * fovea_deg + mar0_deg);
    return std::min(g, std::ldexp(1.0, max_gaze_levels));
}

Ranges make_ranges(const std::vector<float>& eps, double k_px, double tol) {
    Ranges r{};
    const size_t n = std::min(eps.size(), static_cast<size_t>(kMaxLevels));
    for (size_t L = 1; L < n; ++L) // strictly increasing, so lambda is well defined
        r[L] = static_cast<float>(std::max(eps[L] * k_px / tol, r[L - 1] * 1.01 + 1e-3));
    return r;
}

double lod_lambda(const Ranges& R, int levels, double d) {
    for (int L = 0; L + 1 < levels; ++L)
        if (d < R[L + 1]) return L + (d - R[L]) / (R[L + 1] - R[L]);
    return std::max(0, levels - 1);
}

Ranges vertex_ranges(const LodSelection& s, const TerrainMesh& m, glm::vec2 ij) {
    const int i = static_cast<int>(ij.x), j = static_cast<int>(ij.y), B = m.block, nb = m.blocks_per_side;
    Ranges r{};
    for (int by = std::max(0, (j - 1) / B); by <= std::min(j / B, nb - 1); ++by)
        for (int bx = std::max(0, (i - 1) / B); bx <= std::min(i / B, nb - 1); ++bx)
            if (i >= bx * B && i <= (bx + 1) * B && j >= by * B && j <= (by + 1) * B) {
                const Ranges& b = s.blocks[m.block_index(bx, by)].R;
                for (int L = 0; L < kMaxLevels; ++L) r[L] = std::max(r[L], b[L]);
            }
    return r;
}

LodSelection select_lod(const TerrainMesh& m, const GazeView& view, const LodParams& p) {
    LodSelection s;
    s.mode = p.mode;
    s.acuity = p.acuity;
    s.eye = view.camera.position;
    s.gaze_dir = glm::normalize(view.gaze_dir);
    // Pixels per radian at distance 1, made conservative for off-axis points:
    // a displacement seen at angle theta from the axis projects 1/cos^2(theta)
    // larger, so use the image corner's theta.
    const double ty = std::tan(view.camera.fovy_rad / 2);
    const double corner = std::atan(ty * std::sqrt(1.0 + view.camera.aspect * view.camera.aspect));
    s.k_px = view.height / (2.0 * ty) / (std::cos(corner) * std::cos(corner));
    s.levels = std::min(m.levels, kMaxLevels);
    s.spacing_m = glm::length(m.p(0, 1, 0) - m.p(0, 0, 0));
    const int nb = m.blocks_per_side;
    s.blocks.resize(static_cast<size_t>(nb) * nb);
    const glm::mat4 clip = view.camera.projection() * view.camera.view();
    const int lmax = m.levels - 1;
    std::vector<double> d_eff(static_cast<size_t>(nb) * nb, 0.0);
    for (int i = 0; i < nb * nb; ++i) s.blocks[i].R = make_ranges(m.block_error_m[i], s.k_px, p.tolerance_px);
    for (int i = 0; i < nb * nb; ++i) {
        const auto& [lo, hi] = m.block_bounds[i];
        BlockLod& b = s.blocks[i];
        b.visible = box_visible(clip, lo, hi);
        if (p.mode == LodMode::Full) {
            b.level = 0;
            continue;
        }
        // Conservative: nearest point of the box, smallest eccentricity of its bounding sphere.
        const glm::vec3 nearest = glm::clamp(s.eye, lo, hi);
        const double d = glm::length(nearest - s.eye);
        const glm::vec3 c = (lo + hi) * 0.5f;
        const double rad = glm::length(hi - lo) * 0.5, dc = glm::length(c - s.eye);
        double e = 0;
        if (dc > rad) e = std::max(0.0, ecc_deg(c - s.eye, s.gaze_dir) - std::asin(rad / dc) * kDeg);
        d_eff[i] = d * gain_for(s, e);
        b.level = std::clamp(static_cast<int>(std::floor(lod_lambda(b.R, s.levels, d_eff[i]))), 0, lmax);
    }
    // At most one level between 8-neighbours (refine, never coarsen). Strict:
    // a block coarser than a neighbour must also be fine enough for that
    // neighbour's roughness, since the neighbour's edge is forced onto this
    // block's surface and that shapes the neighbour's triangles along the edge
    // (without it those strips can exceed the tolerance a little).
    for (bool changed = true; changed && p.mode != LodMode::Full;) {
        changed = false;
        for (int by = 0; by < nb; ++by)
            for (int bx = 0; bx < nb; ++bx) {
                const int bi = m.block_index(bx, by);
                BlockLod& b = s.blocks[bi];
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int x = bx + dx, y = by + dy;
                        if (x < 0 || y < 0 || x >= nb || y >= nb) continue;
                        const BlockLod& a = s.blocks[m.block_index(x, y)];
                        if (!p.strict || a.level >= b.level) continue;
                        Ranges r = b.R;
                        for (int L = 0; L < kMaxLevels; ++L) r[L] = std::max(r[L], a.R[L]);
                        const int lim = std::clamp(static_cast<int>(std::floor(lod_lambda(r, s.levels, d_eff[bi]))), 0, lmax);
                        if (lim < b.level) {
                            b.level = lim;
                            changed = true;
                        }
                    }
            }
        for (int by = 0; by < nb; ++by)
            for (int bx = 0; bx < nb; ++bx) {
                int& L = s.blocks[m.block_index(bx, by)].level;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int x = bx + dx, y = by + dy;
                        if (x < 0 || y < 0 || x >= nb || y >= nb) continue;
                        const int lim = s.blocks[m.block_index(x, y)].level + 1;
                        if (L > lim) {
                            L = lim;
                            changed = true;
                        }
                    }
            }
    }
    // Forced morph on edges and corners shared with a different level.
    auto level_at = [&](int x, int y) {
        return (x < 0 || y < 0 || x >= nb || y >= nb) ? -1 : s.blocks[m.block_index(x, y)].level;
    };
    for (int by = 0; by < nb; ++by)
        for (int bx = 0; bx < nb; ++bx) {
            BlockLod& b = s.blocks[m.block_index(bx, by)];
            auto force = [&](std::initializer_list<int> others) {
                int f = -1;
                for (int o : others) {
                    if (o < 0) continue;
                    if (o > b.level) f = 1;
                    else if (o < b.level && f != 1) f = 0;
                }
                return f;
            };
            b.edge_force = {force({level_at(bx - 1, by)}), force({level_at(bx + 1, by)}),
                            force({level_at(bx, by - 1)}), force({level_at(bx, by + 1)})};
            b.corner_force = {force({level_at(bx - 1, by), level_at(bx, by - 1), level_at(bx - 1, by - 1)}),
                              force({level_at(bx + 1, by), level_at(bx, by - 1), level_at(bx + 1, by - 1)}),
                              force({level_at(bx - 1, by), level_at(bx, by + 1), level_at(bx - 1, by + 1)}),
                              force({level_at(bx + 1, by), level_at(bx, by + 1), level_at(bx + 1, by + 1)})};
            if (b.visible) {
                const long q = m.block >> b.level;
                s.triangles += 2 * q * q + 8 * q; // surface + skirt (scene_terrain.h)
                ++s.visible_blocks;
            }
        }
    return s;
}

float vertex_morph(const LodSelection& s, const TerrainMesh& m, int bi, glm::vec3 pos, glm::vec2 ij) {
    if (s.mode == LodMode::Full) return 0.0f;
    const BlockLod& b = s.blocks[bi];
    const int bx = bi % m.blocks_per_side, by = bi / m.blocks_per_side;
    const float i0 = static_cast<float>(bx * m.block), i1 = i0 + m.block;
    const float j0 = static_cast<float>(by * m.block), j1 = j0 + m.block;
    const bool w = ij.x == i0, e = ij.x == i1, so = ij.y == j0, no = ij.y == j1;
    int f = -1;
    if ((w || e) && (so || no)) f = b.corner_force[(no ? 2 : 0) + (e ? 1 : 0)];
    else if (w) f = b.edge_force[0];
    else if (e) f = b.edge_force[1];
    else if (so) f = b.edge_force[2];
    else if (no) f = b.edge_force[3];
    if (f >= 0) return static_cast<float>(f);
    const glm::vec3 d = pos - s.eye;
    // The vertex's morph also shapes the triangles around it: use the distance
    // of the nearest point they can hold (one level-L quad diagonal closer).
    const double reach = s.spacing_m * std::sqrt(2.0) * (1 << s.blocks[bi].level);
    const double dist = std::max(glm::length(d) - reach, 0.0);
    const double lam = lod_lambda(vertex_ranges(s, m, ij), s.levels, dist * gain_for(s, ecc_deg(d, s.gaze_dir)));
    return static_cast<float>(std::clamp(lam - b.level, 0.0, 1.0));
}

glm::vec3 rendered_position(const LodSelection& s, const TerrainMesh& m, int i, int j) {
    const int bx = std::min(i / m.block, m.blocks_per_side - 1), by = std::min(j / m.block, m.blocks_per_side - 1);
    return rendered_position_in_block(s, m, m.block_index(bx, by), i, j);
}

glm::vec3 rendered_position_in_block(const LodSelection& s, const TerrainMesh& m, int bi, int i, int j) {
    const int L = s.blocks[bi].level;
    const int step = 1 << L;
    const int nl = m.n(L);
    // Quad of this block's level-L grid containing the node.
    const int bx = bi % m.blocks_per_side, by = bi / m.blocks_per_side;
    const int q0i = bx * (m.block >> L), q0j = by * (m.block >> L), qn = (m.block >> L) - 1;
    const int qi = std::clamp(i / step, q0i, q0i + qn), qj = std::clamp(j / step, q0j, q0j + qn);
    const float fu = static_cast<float>(i - qi * step) / step, fv = static_cast<float>(j - qj * step) / step;
    auto morphed = [&](int a, int b) {
        const TerrainVertex& v = m.vertices[L][static_cast<size_t>(b) * (nl + 1) + a];
        const float k = vertex_morph(s, m, bi, v.pos, v.ij);
        return k >= 1.0f ? v.morph : v.pos + (v.morph - v.pos) * k;
    };
    const glm::vec3 p00 = morphed(qi, qj), p10 = morphed(qi + 1, qj), p01 = morphed(qi, qj + 1), p11 = morphed(qi + 1, qj + 1);
    if (fu >= fv) return p00 + fu * (p10 - p00) + fv * (p11 - p10);
    return p00 + fv * (p01 - p00) + fu * (p11 - p01);
}

LodError evaluate_lod_error(const LodSelection& s, const TerrainMesh& m, const GazeView& view, double fovea_deg) {
    LodError err;
    const glm::mat4 clip = view.camera.projection() * view.camera.view();
    auto to_px = [&](glm::vec3 p, glm::vec2& out) {
        const glm::vec4 c = clip * glm::vec4(p, 1.0f);
        if (c.w <= view.camera.near_m) return false;
        out = {(c.x / c.w * 0.5f + 0.5f) * view.width, (c.y / c.w * 0.5f + 0.5f) * view.height};
        return out.x >= 0 && out.y >= 0 && out.x <= view.width && out.y <= view.height;
    };
    for (int j = 0; j <= m.n0; ++j)
        for (int i = 0; i <= m.n0; ++i) {
            const int bi = m.block_index(std::min(i / m.block, m.blocks_per_side - 1), std::min(j / m.block, m.blocks_per_side - 1));
            if (!s.blocks[bi].visible) continue;
            const glm::vec3 truth = m.p(0, i, j);
            glm::vec2 a(0), b(0);
            if (!to_px(truth, a)) continue;
            b = a;
            to_px(rendered_position(s, m, i, j), b);
            const double e = glm::length(a - b);
            if (ecc_deg(truth - view.camera.position, glm::normalize(view.gaze_dir)) <= fovea_deg) {
                err.max_fovea_px = std::max(err.max_fovea_px, e);
                ++err.nodes_fovea;
            } else {
                err.max_periphery_px = std::max(err.max_periphery_px, e);
                ++err.nodes_periphery;
            }
        }
    return err;
}

} // namespace fovea::render

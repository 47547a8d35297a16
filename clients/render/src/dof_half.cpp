// Half-resolution gather of large blurs (DofSettings::half_res; the shader and
// the reasoning in dof_half_shaders.h). Runs after the CoC (packed) and near
// passes, on the blurred tiles only; the composite reads its result for radii
// >= half_from_px.
#include "dof.h"

#include "dof_half_shaders.h"
#include "dof_shaders.h"

#include <glm/gtc/type_ptr.hpp>

namespace fovea::render {

namespace {
const std::vector<float> kWholeFrame{-1, -1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1}; // one NDC quad
} // namespace

void DofRenderer::gather_half(const DofSettings& s, bool use_near, float focus_m, float scale, float max_radius) {
    const int hw = (w_ + 1) / 2, hh = (h_ + 1) / 2;
    if (half_.width() != hw || half_.height() != hh) {
        half_ = Texture2D(hw, hh, GL_RGBA16F, GL_NEAREST);
        half_fbo_ = Framebuffer(&half_, nullptr, nullptr);
    }
    if (!half_gather_prog_.id()) {
        // Drawn as tile quads (or one quad): the vertex shader takes NDC corners.
        half_gather_prog_ = make_program(shaders::kTileVs, shaders::kHalfGather, "dof.half_gather");
    }
    half_fbo_.bind();
    const Program& p = half_gather_prog_;
    glUseProgram(p.id());
    coc_.bind(0);
    if (use_near) near_blurred_.bind(1);
    pack_.bind(2);
    glUniform1i(uniform(p, "u_coc"), 0);
    glUniform1i(uniform(p, "u_near_blurred"), 1);
    glUniform1i(uniform(p, "u_pack"), 2);
    glUniform1i(uniform(p, "u_use_near"), use_near ? 1 : 0);
    glUniform1f(uniform(p, "u_max_radius"), max_radius);
    glUniform1f(uniform(p, "u_focus"), focus_m);
    glUniform1f(uniform(p, "u_scale"), scale);
    glUniform1f(uniform(p, "u_tap_spacing"), s.half_spacing_px > 0 ? s.half_spacing_px : s.tap_spacing_px);
    glUniform1f(uniform(p, "u_half_from"), s.half_from_px);
    glUniform1i(uniform(p, "u_tap_count"), 8);
    const auto& t = taps(71);
    glUniform2fv(uniform(p, "u_taps"), 71, glm::value_ptr(t[0]));
    float len[71];
    for (int i = 0; i < 71; ++i) len[i] = glm::length(t[i]);
    glUniform1fv(uniform(p, "u_tap_len"), 71, len);
    // Tile quads map onto the half-res target exactly when the size is even.
    if (s.tile_skip && w_ % 2 == 0 && h_ % 2 == 0)
        draw_quads(blur_quads_);
    else
        draw_quads(kWholeFrame);
    glBindVertexArray(0);
}

} // namespace fovea::render

#include "dof.h"

#include "dof_shaders.h"
#include "poisson_disk.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace fovea::render {

namespace {

void set_taps(const Program& p, int count) {
    const auto& t = DofRenderer::taps(count);
    glUniform2fv(uniform(p, "u_taps"), count, glm::value_ptr(t[0]));
    glUniform1i(uniform(p, "u_tap_count"), count);
    float len[71];
    for (int i = 0; i < count; ++i) len[i] = glm::length(t[i]);
    glUniform1fv(uniform(p, "u_tap_len"), count, len);
}

} // namespace

const std::vector<glm::vec2>& DofRenderer::taps(int count) {
    static const std::map<int, std::vector<glm::vec2>> cache = [] {
        std::map<int, std::vector<glm::vec2>> m;
        for (int n : {8, 16, 22, 32, 43, 49, 71}) m[n] = poisson_disk(n);
        return m;
    }();
    auto it = cache.find(count);
    if (it == cache.end()) throw std::invalid_argument("unsupported tap count (8,16,22,32,43,49,71)");
    return it->second;
}

DofRenderer::DofRenderer(int width, int height)
    : w_(width), h_(height), coc_(width, height, GL_RGBA16F, GL_NEAREST),
      pack_(width, height, GL_RGBA16F, GL_LINEAR),
      coc_fbo_(&coc_, nullptr, nullptr), coc_pack_fbo_(&coc_, &pack_, nullptr),
      coc_prog_(make_program(kFullscreenVs, shaders::kCoc, "dof.coc")),
      coc_pack_prog_(make_program(kFullscreenVs, shaders::kCocPacked, "dof.coc_packed")),
      tile_prog_(make_program(kFullscreenVs, shaders::kTileMax, "dof.tile_max")),
      down_prog_(make_program(kFullscreenVs, shaders::kNearDown, "dof.near_down")),
      blur_prog_(make_program(kFullscreenVs, shaders::kBlur1d, "dof.near_blur")),
      comp_prog_(make_program(kFullscreenVs, shaders::kComposite, "dof.composite")),
      comp_tile_prog_(make_program(shaders::kTileVs, shaders::kComposite, "dof.composite_tiles")),
      copy_prog_(make_program(shaders::kTileVs, shaders::kCopy, "dof.copy")),
      quad_vao_(make_vertex_array()), quad_vbo_(make_buffer()) {
    glBindVertexArray(quad_vao_.id());
    glBindBuffer(GL_ARRAY_BUFFER, quad_vbo_.id());
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindVertexArray(0);
    gl_check("DofRenderer init");
}

void DofRenderer::ensure_near_targets(int factor) {
    if (factor == near_factor_) return;
    if (factor < 1 || factor > 16) throw std::invalid_argument("near downsample factor must be 1..16");
    const int lw = (w_ + factor - 1) / factor, lh = (h_ + factor - 1) / factor;
    near_shrunk_ = Texture2D(lw, lh, GL_R16F);
    near_tmp_ = Texture2D(lw, lh, GL_R16F);
    near_blurred_ = Texture2D(lw, lh, GL_R16F);
    shrunk_fbo_ = Framebuffer(&near_shrunk_, nullptr, nullptr);
    tmp_fbo_ = Framebuffer(&near_tmp_, nullptr, nullptr);
    blurred_fbo_ = Framebuffer(&near_blurred_, nullptr, nullptr);
    near_factor_ = factor;
}

void DofRenderer::classify_tiles(const DofSettings& s, DofStats& st) {
    const int tw = (w_ + s.tile - 1) / s.tile, th = (h_ + s.tile - 1) / s.tile;
    if (tile_size_ != s.tile) {
        tiles_ = Texture2D(tw, th, GL_RG16F, GL_NEAREST);
        tiles_fbo_ = Framebuffer(&tiles_, nullptr, nullptr);
        tile_size_ = s.tile;
    }
    tiles_fbo_.bind();
    glUseProgram(tile_prog_.id());
    coc_.bind(0);
    glUniform1i(uniform(tile_prog_, "u_coc"), 0);
    glUniform1i(uniform(tile_prog_, "u_tile"), s.tile);
    tri_.draw();
    tile_data_.resize(static_cast<size_t>(tw) * th * 2);
    glReadPixels(0, 0, tw, th, GL_RG, GL_FLOAT, tile_data_.data());
    // Neighbourhood max (3x3 tiles): a blur may reach one tile into a
    // neighbour as long as the max radius stays below the tile size.
    tile_nbr_.assign(static_cast<size_t>(tw) * th, 0.0f);
    blur_quads_.clear();
    copy_quads_.clear();
    st.tiles_total = tw * th;
    for (int y = 0; y < th; ++y)
        for (int x = 0; x < tw; ++x) {
            const size_t i = static_cast<size_t>(y) * tw + x;
            st.max_near_radius = std::max(st.max_near_radius, tile_data_[2 * i]);
            st.max_radius = std::max(st.max_radius, tile_data_[2 * i + 1]);
            float m = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int nx = std::clamp(x + dx, 0, tw - 1), ny = std::clamp(y + dy, 0, th - 1);
                    m = std::max(m, tile_data_[2 * (static_cast<size_t>(ny) * tw + nx) + 1]);
                }
            tile_nbr_[i] = m;
            const float x0 = 2.0f * x * s.tile / w_ - 1, x1 = 2.0f * std::min((x + 1) * s.tile, w_) / w_ - 1;
            const float y0 = 2.0f * y * s.tile / h_ - 1, y1 = 2.0f * std::min((y + 1) * s.tile, h_) / h_ - 1;
            auto& q = m >= 0.5f ? blur_quads_ : copy_quads_;
            q.insert(q.end(), {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1});
            if (m >= 0.5f) ++st.tiles_blurred;
        }
}

void DofRenderer::draw_quads(const std::vector<float>& ndc) {
    if (ndc.empty()) return;
    glBindVertexArray(quad_vao_.id());
    glBindBuffer(GL_ARRAY_BUFFER, quad_vbo_.id());
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ndc.size() * sizeof(float)), ndc.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(ndc.size() / 2));
}

DofStats DofRenderer::apply(const Texture2D& colour, const Texture2D& depth, const Framebuffer& out,
                            float near_m, float far_m, float fovy_rad, const Lens& lens, double focus_m,
                            const DofSettings& s) {
    DofStats st;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    const float max_radius = static_cast<float>(lens.max_radius_frac * h_);
    // 1. CoC (Eq. 1), near and far separately.
    const bool packed = s.packed || s.half_res;
    const Program& cp = packed ? coc_pack_prog_ : coc_prog_;
    const float scale = static_cast<float>(coc_pixel_scale(lens, focus_m, fovy_rad, h_));
    (packed ? coc_pack_fbo_ : coc_fbo_).bind();
    glUseProgram(cp.id());
    depth.bind(0);
    colour.bind(1);
    glUniform1i(uniform(cp, "u_depth"), 0);
    glUniform1i(uniform(cp, "u_colour"), 1);
    glUniform1f(uniform(cp, "u_near"), near_m);
    glUniform1f(uniform(cp, "u_far"), far_m);
    glUniform1f(uniform(cp, "u_focus"), static_cast<float>(focus_m));
    glUniform1f(uniform(cp, "u_scale"), scale);
    glUniform1f(uniform(cp, "u_max_radius"), max_radius);
    tri_.draw();

    // 2. Tile classification (optional).
    bool need_near = s.seed_pipeline;
    if (s.tile_skip) {
        // A tile must be at least the max radius wide so that the 3x3
        // neighbourhood covers every pixel a blur (or Eq. 2) can reach.
        DofSettings ts = s;
        ts.tile = std::max(s.tile, static_cast<int>(std::ceil(max_radius)));
        classify_tiles(ts, st);
        need_near = need_near && st.max_near_radius >= 0.5f;
    }
    // 3. Near field: downsample (max) and blur.
    if (need_near) {
        ensure_near_targets(s.downsample);
        shrunk_fbo_.bind();
        glUseProgram(down_prog_.id());
        coc_.bind(0);
        glUniform1i(uniform(down_prog_, "u_coc"), 0);
        glUniform1i(uniform(down_prog_, "u_factor"), s.downsample);
        tri_.draw();
        // Blur wide enough to spread the largest near CoC past the silhouette.
        const int radius = std::max(1, static_cast<int>(std::ceil(max_radius / s.downsample)));
        const float sigma = std::max(0.5f, radius / 2.0f);
        glUseProgram(blur_prog_.id());
        glUniform1i(uniform(blur_prog_, "u_src"), 0);
        glUniform1i(uniform(blur_prog_, "u_radius"), radius);
        glUniform1f(uniform(blur_prog_, "u_sigma"), sigma);
        tmp_fbo_.bind();
        near_shrunk_.bind(0);
        glUniform2f(uniform(blur_prog_, "u_dir"), 1.0f / near_shrunk_.width(), 0.0f);
        tri_.draw();
        blurred_fbo_.bind();
        near_tmp_.bind(0);
        glUniform2f(uniform(blur_prog_, "u_dir"), 0.0f, 1.0f / near_shrunk_.height());
        tri_.draw();
    }
    st.near_pass = need_near;
    // Large blurs at half resolution (only when some pixel can use them).
    const bool half = s.half_res && (!s.tile_skip || st.max_radius >= s.half_from_px);
    if (half) gather_half(s, need_near, static_cast<float>(focus_m), scale, max_radius);

    // 4. Composite with the Poisson gather.
    if (s.prefilter) {
        colour.bind(0);
        glGenerateMipmap(GL_TEXTURE_2D);
    }
    out.bind();
    const Program& comp = s.tile_skip ? comp_tile_prog_ : comp_prog_;
    glUseProgram(comp.id());
    colour.bind(0);
    coc_.bind(1);
    if (need_near) near_blurred_.bind(2);
    glUniform1i(uniform(comp, "u_colour"), 0);
    glUniform1i(uniform(comp, "u_coc"), 1);
    glUniform1i(uniform(comp, "u_near_blurred"), 2);
    pack_.bind(3);
    glUniform1i(uniform(comp, "u_pack"), 3);
    glUniform1i(uniform(comp, "u_packed"), packed ? 1 : 0);
    if (half) half_.bind(4);
    glUniform1i(uniform(comp, "u_half_tex"), 4);
    glUniform1i(uniform(comp, "u_half"), half ? 1 : 0);
    glUniform1f(uniform(comp, "u_half_from"), s.half_from_px);
    glUniform1f(uniform(comp, "u_focus"), static_cast<float>(focus_m));
    glUniform1f(uniform(comp, "u_scale"), scale);
    glUniform1i(uniform(comp, "u_use_near"), need_near ? 1 : 0);
    glUniform1i(uniform(comp, "u_early_out"), s.tile_skip ? 1 : 0);
    glUniform1i(uniform(comp, "u_prefilter"), s.prefilter ? 1 : 0);
    glUniform1f(uniform(comp, "u_max_radius"), max_radius);
    if (s.adaptive_taps) { // upload the 71-tap set; u_tap_count is the minimum
        set_taps(comp, 71);
        glUniform1i(uniform(comp, "u_tap_count"), s.taps);
    } else {
        set_taps(comp, s.taps);
    }
    glUniform1i(uniform(comp, "u_adaptive"), s.adaptive_taps ? 1 : 0);
    glUniform1f(uniform(comp, "u_tap_spacing"), s.tap_spacing_px);
    if (s.tile_skip) {
        draw_quads(blur_quads_);
        glUseProgram(copy_prog_.id());
        glUniform1i(uniform(copy_prog_, "u_colour"), 0);
        draw_quads(copy_quads_);
    } else {
        tri_.draw();
    }
    glBindVertexArray(0);
    gl_check("DofRenderer::apply");
    return st;
}

} // namespace fovea::render

// Post-process depth of field (seed 000 §3.1, Fig. 6) and the plain
// full-resolution gather it is benchmarked against.
//
// Seed pipeline: CoC (Eq. 1, near/far separate) -> near CoC downsampled by
// `downsample` per axis (max) -> Gaussian blur -> extrapolated near CoC
// (Eq. 2) -> Poisson gather with radius max(near, far).
// Options that skip what a frame does not need: tile classification
// (tile max, 3x3 neighbourhood max; tiles under 0.5 px are copied, not
// blurred) and no near-field passes when no pixel is in front of focus.
#pragma once

#include "dof_math.h"
#include "gl_util.h"

#include <glm/glm.hpp>

#include <vector>

namespace fovea::render {

struct DofSettings {
    bool seed_pipeline = true; // false: plain gather, per-pixel CoC, no Eq. 2
    int downsample = 4;        // near CoC reduction per axis (Hammon: 4, measured better; seed: 8)
    int taps = 16;             // Poisson taps of the gather (<= 71)
    bool tile_skip = false;    // tile classification + near-field skip + per-pixel early out
    int tile = 16;             // tile size in pixels
    bool prefilter = false;    // taps read the colour mip level matching their spacing
    bool adaptive_taps = false; // taps grow with the radius: `taps` at least, up to 71
    float tap_spacing_px = 1.5f; // adaptive: target distance between taps
    bool packed = false;       // one fetch per tap: colour + signed blur packed in RGBA16F
    bool half_res = false;     // radii >= half_from_px gathered at half resolution (implies packed)
    float half_from_px = 3.0f;
    float half_spacing_px = 0; // tap spacing of the half-res gather (0: tap_spacing_px)
};

// What the last apply() did, for the bench and tests.
struct DofStats {
    int tiles_total = 0, tiles_blurred = 0;
    bool near_pass = false;
    float max_near_radius = 0, max_radius = 0; // from tile max (tile_skip only)
};

class DofRenderer {
public:
    DofRenderer(int width, int height);
    // colour: scene colour; depth: its depth texture; writes into `out`
    // (bound framebuffer of the same size). Focus d0 in metres.
    DofStats apply(const Texture2D& colour, const Texture2D& depth, const Framebuffer& out,
                   float near_m, float far_m, float fovy_rad, const Lens& lens, double focus_m,
                   const DofSettings& s);

    // Taps of the gather, exposed so tests can check the disk.
    static const std::vector<glm::vec2>& taps(int count);

private:
    void classify_tiles(const DofSettings& s, DofStats& st);
    void ensure_near_targets(int factor);
    void draw_quads(const std::vector<float>& ndc);
    // Half-resolution gather of the large blurs (dof_half.cpp).
    void gather_half(const DofSettings& s, bool use_near, float focus_m, float scale, float max_radius);

    int w_, h_;
    Texture2D coc_, pack_;
    Framebuffer coc_fbo_, coc_pack_fbo_;
    int near_factor_ = 0;
    Texture2D near_shrunk_, near_tmp_, near_blurred_;
    Framebuffer shrunk_fbo_, tmp_fbo_, blurred_fbo_;
    int tile_size_ = 0;
    Texture2D tiles_;
    Framebuffer tiles_fbo_;
    std::vector<float> tile_data_, tile_nbr_;
    std::vector<float> blur_quads_, copy_quads_;
    Texture2D half_;
    Framebuffer half_fbo_;
    Program half_gather_prog_;
    Program coc_prog_, coc_pack_prog_, tile_prog_, down_prog_, blur_prog_, comp_prog_, comp_tile_prog_, copy_prog_;
    FullscreenTriangle tri_;
    VertexArray quad_vao_;
    Buffer quad_vbo_;
};

} // namespace fovea::render

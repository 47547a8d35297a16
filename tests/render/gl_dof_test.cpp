// Depth of field on real GL: the in-focus region follows the gaze, tile and
// near-field skipping change nothing measurable, the reference is sane.
#include "accum_reference.h"
#include "frame_renderer.h"
#include "gl_test_util.h"
#include "metrics.h"
#include "readback.h"
#include "scene_room.h"

#include <gtest/gtest.h>

using namespace fovea::render;
using fovea::render::test::context;
using fovea::render::test::sharpness;

namespace {

constexpr int W = 320, H = 180;
const glm::vec2 kPainting{0.5f, 0.36f}, kPole{0.235f, 0.5f};

struct Rig {
    RoomScene scene;
    FrameRenderer fr{W, H};
    Camera cam = scene.camera_at(0, static_cast<float>(W) / H);
    Lens lens;
    Rig() { lens.aperture_m = 0.036; }

    Image render(glm::vec2 gaze, const DofSettings& s, DofStats* stats = nullptr, double* focus = nullptr) {
        fr.draw_scene(scene, cam);
        const double d0 = fr.focus_target(cam, gaze, 1.0);
        if (focus) *focus = d0;
        const DofStats st = fr.apply_dof(cam, lens, d0, s);
        if (stats) *stats = st;
        gl_check("test render");
        return read_framebuffer(fr.output());
    }
};

} // namespace

TEST(DofGl, InFocusRegionFollowsGaze) {
    context();
    Rig rig;
    DofSettings s;
    const double r = 1.5 * rig.fr.px_per_deg(rig.cam);
    double d_far = 0, d_near = 0;
    const Image at_painting = rig.render(kPainting, s, nullptr, &d_far);
    const Image at_pole = rig.render(kPole, s, nullptr, &d_near);
    EXPECT_GT(d_far, 7.0);  // back wall ~8.8 m along the axis
    EXPECT_LT(d_near, 2.5); // pole ~1.8 m
    const double px = kPainting.x * W, py = kPainting.y * H, qx = kPole.x * W, qy = kPole.y * H;
    // Each region is sharper when looked at than when the gaze is elsewhere...
    EXPECT_GT(sharpness(at_painting, px, py, r), 1.5 * sharpness(at_pole, px, py, r));
    EXPECT_GT(sharpness(at_pole, qx, qy, r), 1.5 * sharpness(at_painting, qx, qy, r));
    // ...and the gazed-at region keeps nearly all of its pinhole sharpness.
    rig.fr.draw_scene(rig.scene, rig.cam);
    rig.fr.copy_scene_to_output();
    const Image pinhole = read_framebuffer(rig.fr.output());
    EXPECT_GT(sharpness(at_painting, px, py, r), 0.85 * sharpness(pinhole, px, py, r));
    EXPECT_GT(sharpness(at_pole, qx, qy, r), 0.85 * sharpness(pinhole, qx, qy, r));
}

TEST(DofGl, TileSkipAndNearSkipChangeNothingMeasurable) {
    context();
    Rig rig;
    DofSettings full, tiles;
    tiles.tile_skip = true;
    DofStats st;
    for (glm::vec2 g : {kPainting, kPole}) {
        const Image a = rig.render(g, full), b = rig.render(g, tiles, &st);
        const ErrorReport e = compare_images(a, b, 13.6, Disk{});
        EXPECT_LT(e.frame.flip, 0.002);
        EXPECT_GT(st.tiles_total, 0);
    }
    // Focus on the nearest object: no pixel is in front, so no near passes.
    rig.render(kPole, tiles, &st);
    EXPECT_FALSE(st.near_pass);
    EXPECT_LT(st.max_near_radius, 0.5f);
    // Focus far: the pole is in front and needs the near field.
    rig.render(kPainting, tiles, &st);
    EXPECT_TRUE(st.near_pass);
    EXPECT_LT(st.tiles_blurred, st.tiles_total);
}

TEST(DofGl, PackedTapsMatchTheTwoFetchGather) {
    // One RGBA16F fetch per tap (colour + signed blur) instead of colour and
    // CoC: the same image up to the half-float blur and the signed-blur
    // front test, for the seed pipeline and the plain gather.
    context();
    Rig rig;
    for (bool seed : {true, false}) {
        DofSettings a, b;
        a.seed_pipeline = b.seed_pipeline = seed;
        a.adaptive_taps = b.adaptive_taps = seed;
        a.tile_skip = b.tile_skip = seed;
        b.packed = true;
        for (glm::vec2 g : {kPainting, kPole}) {
            const ErrorReport e = compare_images(rig.render(g, a), rig.render(g, b), 13.6, Disk{});
            EXPECT_LT(e.frame.flip, 0.003) << (seed ? "seed" : "gather");
        }
    }
}

TEST(DofGl, HalfResolutionGatherOfLargeBlursMatchesTheFullGather) {
    // Blurs of 3 px and more gathered at half resolution and upsampled
    // bilaterally: close to the full-resolution gather where everything
    // behind the pole blurs (gaze on the pole) and where the pole blurs in
    // front of the sharp painting; no radius reaching half_from: the same image.
    context();
    Rig rig;
    DofSettings full, half;
    full.adaptive_taps = half.adaptive_taps = true;
    full.tile_skip = half.tile_skip = true;
    full.packed = true;
    half.half_res = true;
    for (glm::vec2 g : {kPole, kPainting}) {
        const Image a = rig.render(g, full), b = rig.render(g, half);
        const ErrorReport e = compare_images(a, b, 13.6, Disk{g.x * W, g.y * H, 30});
        EXPECT_LT(e.frame.flip, 0.02) << g.x;
        EXPECT_LT(e.fovea.flip, 0.01) << g.x;
    }
    half.half_from_px = 1000; // never used
    const Image a = rig.render(kPole, full), b = rig.render(kPole, half);
    EXPECT_EQ(a.rgb, b.rgb);
}

TEST(DofGl, SeedPipelineSoftensTheNearSilhouette) {
    // Seed 000 Fig. 4: with focus behind a near occluder, the plain gather
    // keeps the occluder's silhouette hard against the in-focus background;
    // Eq. 2 spreads the blur across it. Compare both against the reference.
    context();
    Rig rig;
    DofSettings seed, plain;
    plain.seed_pipeline = false;
    plain.taps = 16;
    double d0 = 0;
    const Image a = rig.render(kPainting, seed, nullptr, &d0);
    const Image b = rig.render(kPainting, plain);
    AccumOptions ao;
    ao.ppd = rig.fr.px_per_deg(rig.cam);
    ao.max_samples = 128;
    const AccumResult ref = accumulate_reference(rig.scene, rig.cam, rig.lens, d0, W, H, ao);
    // Disk over the pole's right silhouette (x ~ 0.27 of the width).
    const Disk edge{0.272 * W, 0.45 * H, 6.0};
    const double ea = compare_images(ref.image, a, ao.ppd, edge).fovea.flip;
    const double eb = compare_images(ref.image, b, ao.ppd, edge).fovea.flip;
    EXPECT_LT(ea, eb);
}

TEST(DofGl, ZeroApertureReferenceEqualsPinhole) {
    context();
    Rig rig;
    rig.lens.aperture_m = 0.0;
    AccumOptions ao;
    ao.start_samples = 4;
    ao.max_samples = 8;
    const AccumResult ref = accumulate_reference(rig.scene, rig.cam, rig.lens, 5.0, W, H, ao);
    rig.fr.draw_scene(rig.scene, rig.cam);
    rig.fr.copy_scene_to_output();
    const Image pin = read_framebuffer(rig.fr.output());
    EXPECT_TRUE(ref.converged);
    EXPECT_LT(compare_images(pin, ref.image, 13.6, Disk{}).frame.flip, 0.01);
}

// Terrain LOD on real GL: no holes or cracks between blocks. Looking down at
// the ground, every pixel must be covered by terrain; a crack would leave
// the cleared depth (1.0) visible.
#include "frame_renderer.h"
#include "gl_test_util.h"
#include "scene_terrain.h"

#include <gtest/gtest.h>

#include <vector>

using namespace fovea::render;
using fovea::render::test::context;

TEST(TerrainGl, NoHolesOrCracksAtLevelTransitions) {
    context();
    constexpr int W = 320, H = 180;
    LodParams p;
    p.tolerance_px = 4.0; // coarse tolerance: many level transitions in view
    TerrainScene scene(synthetic_mars_tile(257), p);
    FrameRenderer fr(W, H);
    std::vector<float> depth(static_cast<size_t>(W) * H);
    int transitions_seen = 0;
    for (int pose = 0; pose < 6; ++pose) {
        for (LodMode mode : {LodMode::Distance, LodMode::Gaze}) {
            p.mode = mode;
            scene.set_lod(p);
            Camera cam;
            cam.aspect = static_cast<float>(W) / H;
            cam.near_m = 0.5f;
            cam.far_m = 9000.0f;
            const float x = -500.0f + 200.0f * pose, z = 600.0f - 220.0f * pose;
            cam.position = {x, scene.ground_height(x, z) + 150.0f + 60.0f * pose, z};
            cam.yaw_rad = 0.7f * pose;
            cam.pitch_rad = -0.75f; // ground fills the view
            const glm::vec2 gaze(0.15f + 0.14f * pose, 0.8f - 0.1f * pose);
            scene.prepare(GazeView{cam, cam.ray_through(gaze.x, gaze.y), W, H});
            fr.draw_scene(scene, cam);
            glBindFramebuffer(GL_READ_FRAMEBUFFER, fr.scene_fb().id());
            glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
            gl_check("terrain depth readback");
            int holes = 0;
            for (int i = 0; i < W * H; ++i)
                if (depth[i] >= 1.0f) {
                    if (!holes) ADD_FAILURE() << "first hole at x=" << i % W << " y=" << i / W;
                    ++holes;
                }
            EXPECT_EQ(holes, 0) << "pose " << pose << " mode " << static_cast<int>(mode);
            const auto& s = scene.selection();
            const int nb = scene.mesh().blocks_per_side;
            for (int i = 0; i + 1 < nb * nb; ++i)
                if (s.blocks[i].visible && (i + 1) % nb && s.blocks[i + 1].visible)
                    transitions_seen += s.blocks[i].level != s.blocks[i + 1].level;
        }
    }
    EXPECT_GT(transitions_seen, 10);
}

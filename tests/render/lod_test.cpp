// LOD selection: crack-free shared edges, one-level steps, gaze behaviour.
#include "lod.h"
#include "terrain_mesh.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace fovea::render;

namespace {

struct Fixture {
    TerrainMesh mesh = build_terrain_mesh(synthetic_mars_tile(257), 16);
    GazeView view(float x, float y, float yaw, glm::vec2 gaze) const {
        GazeView v;
        v.width = 640;
        v.height = 360;
        v.camera.aspect = 640.0f / 360.0f;
        v.camera.near_m = 0.5f;
        v.camera.far_m = 9000.0f;
        v.camera.position = {x, mesh.p(0, 128, 128).y + 60.0f, y};
        v.camera.yaw_rad = yaw;
        v.camera.pitch_rad = -0.3f;
        v.gaze_dir = v.camera.ray_through(gaze.x, gaze.y);
        return v;
    }
};

} // namespace

TEST(Lod, AcuityGain) {
    AcuityModel a;
    EXPECT_DOUBLE_EQ(a.gain(0), 1.0);
    EXPECT_DOUBLE_EQ(a.gain(a.fovea_deg), 1.0);
    EXPECT_NEAR(a.gain(15.0), (0.0275 * 15 + 1 / 48.0) / (0.0275 * 5 + 1 / 48.0), 1e-12);
    EXPECT_DOUBLE_EQ(a.gain(80.0), 4.0); // capped: at most two levels removed by gaze
}

TEST(Lod, SharedEdgesAreIdenticalFromBothBlocks) {
    Fixture f;
    const TerrainMesh& m = f.mesh;
    int transitions = 0;
    for (int pose = 0; pose < 6; ++pose) {
        for (LodMode mode : {LodMode::Distance, LodMode::Gaze}) {
            LodParams p;
            p.mode = mode;
            const GazeView v = f.view(-600.0f + 240.0f * pose, 900.0f - 300.0f * pose, 0.4f * pose - 1.0f,
                                      {0.2f + 0.12f * pose, 0.7f - 0.08f * pose});
            const LodSelection s = select_lod(m, v, p);
            const int nb = m.blocks_per_side, B = m.block;
            for (int by = 0; by < nb; ++by)
                for (int bx = 0; bx < nb; ++bx) {
                    const int a = m.block_index(bx, by);
                    for (int dx = -1; dx <= 1; ++dx)
                        for (int dy = -1; dy <= 1; ++dy) { // <= 1 level between 8-neighbours
                            const int x = bx + dx, y = by + dy;
                            if (x < 0 || y < 0 || x >= nb || y >= nb) continue;
                            EXPECT_LE(std::abs(s.blocks[a].level - s.blocks[m.block_index(x, y)].level), 1);
                        }
                    if (bx + 1 < nb) { // east edge, every level-0 node on it
                        const int b = m.block_index(bx + 1, by);
                        transitions += s.blocks[a].level != s.blocks[b].level;
                        for (int j = by * B; j <= (by + 1) * B; ++j) {
                            const glm::vec3 pa = rendered_position_in_block(s, m, a, (bx + 1) * B, j);
                            const glm::vec3 pb = rendered_position_in_block(s, m, b, (bx + 1) * B, j);
                            // GPU blocks share these vertices exactly; here each side
                            // re-interpolates, so allow float rounding (positions ~km).
                            ASSERT_LT(glm::length(pa - pb), 1e-3f) << "crack at node " << (bx + 1) * B << "," << j << " levels "
                                              << s.blocks[a].level << "/" << s.blocks[b].level;
                        }
                    }
                    if (by + 1 < nb) { // north edge
                        const int b = m.block_index(bx, by + 1);
                        transitions += s.blocks[a].level != s.blocks[b].level;
                        for (int i = bx * B; i <= (bx + 1) * B; ++i)
                            ASSERT_LT(glm::length(rendered_position_in_block(s, m, a, i, (by + 1) * B) -
                                                  rendered_position_in_block(s, m, b, i, (by + 1) * B)),
                                      1e-3f);
                    }
                }
        }
    }
    EXPECT_GT(transitions, 20); // the poses really exercise level changes
}

TEST(Lod, GazeCoarsensOnlyThePeriphery) {
    Fixture f;
    const GazeView v = f.view(0, 600, 0, {0.5f, 0.5f});
    LodParams dist, gaze;
    dist.mode = LodMode::Distance;
    gaze.mode = LodMode::Gaze;
    const LodSelection sd = select_lod(f.mesh, v, dist), sg = select_lod(f.mesh, v, gaze);
    EXPECT_LT(sg.triangles, sd.triangles);
    const LodError ed = evaluate_lod_error(sd, f.mesh, v, 5.0), eg = evaluate_lod_error(sg, f.mesh, v, 5.0);
    EXPECT_GT(eg.nodes_fovea, 0);
    EXPECT_LE(eg.max_fovea_px, 1.0 + 1e-6); // the foveal tolerance holds
    EXPECT_GE(eg.max_periphery_px, ed.max_periphery_px);
    LodParams full;
    full.mode = LodMode::Full;
    const LodSelection sf = select_lod(f.mesh, v, full);
    EXPECT_GT(sf.triangles, sd.triangles);
    EXPECT_EQ(evaluate_lod_error(sf, f.mesh, v, 5.0).max_periphery_px, 0.0);
}

TEST(Lod, FrustumCullsBlocksBehindTheCamera) {
    Fixture f;
    LodParams p;
    const LodSelection s = select_lod(f.mesh, f.view(0, 1200, 0, {0.5f, 0.5f}), p); // near the south edge, looking north
    EXPECT_GT(s.visible_blocks, 0);
    EXPECT_LT(s.visible_blocks, static_cast<int>(s.blocks.size()));
}

TEST(Lod, StrictModeKeepsEveryNodeWithinTolerance) {
    Fixture f;
    for (int pose = 0; pose < 3; ++pose) {
        const GazeView v = f.view(-300.0f + 300.0f * pose, 700.0f, 0.3f * pose, {0.5f, 0.5f});
        LodParams p;
        p.mode = LodMode::Distance;
        p.strict = true;
        const LodError e = evaluate_lod_error(select_lod(f.mesh, v, p), f.mesh, v, 5.0);
        EXPECT_LE(e.max_fovea_px, p.tolerance_px) << pose;
        EXPECT_LE(e.max_periphery_px, p.tolerance_px) << pose;
    }
}

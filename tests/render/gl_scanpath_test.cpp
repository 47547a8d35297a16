// The 3D scanpath in the room (seed 001 Figure 4), rendered for real on Mesa
// (headless): each fixation's sphere covers the pixel its centre projects to,
// a longer fixation's sphere covers more pixels, a saccade segment shows
// between two spheres, and the room shows where nothing was drawn.
#include "frame_renderer.h"
#include "gl_test_util.h"
#include "readback.h"
#include "scanpath.h"
#include "scenes.h"

#include <gtest/gtest.h>

using namespace fovea::render;

namespace {

constexpr int kW = 480, kH = 270;

// Pixel (x right, y down) of a world point.
glm::vec2 project(const Camera& c, glm::vec3 p) {
    const glm::vec4 clip = c.projection() * c.view() * glm::vec4(p, 1.0f);
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    return {(ndc.x * 0.5f + 0.5f) * kW, (0.5f - ndc.y * 0.5f) * kH};
}

bool is_fixation_red(const float* p) { return p[0] > 0.8f && p[1] < 0.5f && p[2] < 0.45f && p[0] - p[1] > 0.4f; }

struct Rendered {
    Image im;
    Camera cam;
};

Rendered render(const ScanpathData* data) {
    test::context();
    Options o;
    o.radiosity = false;
    o.glints = false;
    auto scene = make_scene(o);
    FrameRenderer fr(kW, kH);
    const Camera cam = scene->camera_at(0, float(kW) / kH);
    fr.draw_scene(*scene, cam);
    if (data) {
        ScanpathOverlay overlay(*data);
        fr.scene_fb().bind();
        overlay.draw(cam);
    }
    fr.copy_scene_to_output();
    return {read_framebuffer(fr.output()), cam};
}

// Fixations on the far wall's painting and in mid-room, seen from the camera at (0, 1.5, 0.8); the
// last one behind the striped pillar on the left.
const ScanpathData kPath{{{{-0.3f, 2.0f, -5.5f}, 0.2f},
                          {{0.9f, 1.6f, -5.5f}, 0.8f},
                          {{0.2f, 1.0f, -3.5f}, 0.4f},
                          {{-1.2f, 1.8f, -5.0f}, 0.5f}},
                         {{-0.3f, 1.1f, -2.0f}, {0.0f, 1.1f, -2.3f}, {0.3f, 1.1f, -2.6f}}};
constexpr size_t kVisible = 3;

} // namespace

TEST(Scanpath, SpheresCoverTheirCentresAndGrowWithDuration) {
    const Rendered plain = render(nullptr);
    const Rendered r = render(&kPath);
    std::vector<int> area;
    for (size_t k = 0; k < kVisible; ++k) {
        const glm::vec2 px = project(r.cam, kPath.fixations[k].world);
        ASSERT_TRUE(px.x > 10 && px.x < kW - 10 && px.y > 10 && px.y < kH - 10) << px.x << "," << px.y;
        const float* c = r.im.at(int(px.x), int(px.y));
        EXPECT_TRUE(is_fixation_red(c)) << "at " << px.x << "," << px.y << ": " << c[0] << " " << c[1] << " " << c[2];
        EXPECT_FALSE(is_fixation_red(plain.im.at(int(px.x), int(px.y)))) << "the room itself is red there";
        int n = 0;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                n += is_fixation_red(r.im.at(x, y)) && std::hypot(x - px.x, y - px.y) < 40;
        area.push_back(n);
    }
    // The 0.8 s fixation covers more pixels than the 0.2 s one at the same depth.
    EXPECT_GT(area[1], area[0]);
    // Depth-tested against the scene: the one behind the pillar does not show.
    const glm::vec2 hidden = project(r.cam, kPath.fixations[kVisible].world);
    EXPECT_FALSE(is_fixation_red(r.im.at(int(hidden.x), int(hidden.y))));
}

TEST(Scanpath, SegmentsAndTheHeadPathShowAndTheRoomElsewhere) {
    const Rendered plain = render(nullptr);
    const Rendered r = render(&kPath);
    auto near_colour = [&](glm::vec2 at, glm::vec3 want) {
        // Lines are one pixel wide: look in a 3x3 neighbourhood, in display values.
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const float* p = r.im.at(int(at.x) + dx, int(at.y) + dy);
                const glm::vec3 v(p[0], p[1], p[2]);
                const int top = want.r > want.g ? (want.r > want.b ? 0 : 2) : (want.g > want.b ? 1 : 2);
                if (v[top] > 0.7f && v[top] - std::max({v[(top + 1) % 3], v[(top + 2) % 3]}) > 0.3f) return true;
            }
        return false;
    };
    const glm::vec3 mid = 0.5f * (kPath.fixations[0].world + kPath.fixations[1].world);
    EXPECT_TRUE(near_colour(project(r.cam, mid), kScanpathSaccadeRgb));
    EXPECT_TRUE(near_colour(project(r.cam, kPath.head[1]), kScanpathHeadRgb));
    // Away from everything drawn, the two images are the same room.
    const glm::vec2 far = project(r.cam, {2.5f, 0.3f, -6.0f});
    const float *a = r.im.at(int(far.x), int(far.y)), *b = plain.im.at(int(far.x), int(far.y));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-6);
}

TEST(Scanpath, RadiusGrowsWithTheSquareRootOfDuration) {
    EXPECT_FLOAT_EQ(scanpath_radius_m(0.0f, 1.0f), 0.03f);
    EXPECT_FLOAT_EQ(scanpath_radius_m(1.0f, 1.0f), 0.12f);
    EXPECT_FLOAT_EQ(scanpath_radius_m(0.25f, 1.0f), 0.03f + 0.09f * 0.5f);
}

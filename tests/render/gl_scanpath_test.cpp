// The 3D scanpath in the room (seed 001 Figure 4), rendered for real on Mesa
// (headless): each fixation's sphere covers the pixel its centre projects to,
// a longer fixation's sphere covers more pixels, one behind a pillar is hidden,
// a saccade segment shows between two spheres, and the room shows where nothing
// was drawn; then the same from a recording, through fovea-view --scanpath.
#include "fovea_protocol.h"
#include "frame_renderer.h"
#include "gl_test_util.h"
#include "png_io.h"
#include "readback.h"
#include "scanpath.h"
#include "scenes.h"
#include "sessions/xdf/writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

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

// ---- from a recording: load_scanpath and fovea-view --scanpath ----

namespace {

fovea::xdf::StreamInfo info(const char* name, std::vector<std::string> labels) {
    fovea::xdf::StreamInfo i;
    i.name = name;
    i.type = "Test";
    i.channel_count = uint32_t(labels.size());
    for (auto& l : labels) i.channels.push_back({l, "", ""});
    return i;
}

// kPath as `fovea record` would store it (its channel labels): onset and offset
// event records per fixation, 100 Hz gaze.3d on each fixation's world point
// (plus invalid samples that must be ignored), the head positions.
std::string write_recording(bool with_gaze3d) {
    const std::string path = std::filesystem::temp_directory_path() / ("scanpath_" + std::to_string(getpid()) + ".xdf");
    fovea::xdf::Writer w(path);
    const uint32_t ev = w.add_stream(info("events", {"t_host_ns", "event_type", "phase", "onset_ns", "offset_ns",
                                                     "duration_ms"}));
    const uint32_t g3 = with_gaze3d ? w.add_stream(info("gaze.3d", {"t_host_ns", "flags", "world_x", "world_y", "world_z"})) : 0;
    const uint32_t hd = w.add_stream(info("head", {"t_host_ns", "position_x", "position_y", "position_z"}));
    std::vector<double> et, evv, gt, gv, ht, hv;
    double t = 1e12;
    for (const auto& f : kPath.fixations) {
        const double on = t, off = t + f.duration_s * 1e9;
        for (double phase : {double(FOVEA_PHASE_ONSET), double(FOVEA_PHASE_OFFSET)}) {
            et.push_back((phase == double(FOVEA_PHASE_ONSET) ? on : off) / 1e9);
            evv.insert(evv.end(), {phase == double(FOVEA_PHASE_ONSET) ? on : off, double(FOVEA_EVENT_FIXATION), phase, on,
                                   phase == double(FOVEA_PHASE_ONSET) ? double(INT64_MIN) : off, f.duration_s * 1000.0});
        }
        for (double s = on; s <= off; s += 1e7) {
            gt.push_back(s / 1e9);
            gv.insert(gv.end(), {s, double(FOVEA_G3D_VALID | FOVEA_G3D_WORLD), f.world.x, f.world.y, f.world.z});
            gt.push_back(s / 1e9); // a sample without a world point: ignored
            gv.insert(gv.end(), {s, double(FOVEA_G3D_VALID), 9.0, 9.0, 9.0});
        }
        t = off + 5e7;
    }
    for (size_t k = 0; k < kPath.head.size(); ++k) {
        ht.push_back(1e3 + double(k) * 0.1);
        hv.insert(hv.end(), {1e12 + double(k) * 1e8, kPath.head[k].x, kPath.head[k].y, kPath.head[k].z});
    }
    w.samples(ev, et, evv);
    if (with_gaze3d) w.samples(g3, gt, gv);
    w.samples(hd, ht, hv);
    w.close();
    return path;
}

} // namespace

TEST(Scanpath, LoadsTheFixationsAndHeadPathOfARecording) {
    const std::string path = write_recording(true);
    const ScanpathData d = load_scanpath(path);
    ASSERT_EQ(d.fixations.size(), kPath.fixations.size());
    for (size_t k = 0; k < d.fixations.size(); ++k) {
        EXPECT_NEAR(glm::length(d.fixations[k].world - kPath.fixations[k].world), 0.0f, 1e-5f) << k;
        EXPECT_NEAR(d.fixations[k].duration_s, kPath.fixations[k].duration_s, 1e-6f) << k;
    }
    ASSERT_EQ(d.head.size(), kPath.head.size());
    std::filesystem::remove(path);
    const std::string no3d = write_recording(false);
    try {
        load_scanpath(no3d);
        ADD_FAILURE() << "a recording without gaze.3d was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no 'gaze.3d' stream"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("events, head"), std::string::npos) << e.what();
    }
    std::filesystem::remove(no3d);
}

TEST(Scanpath, FoveaViewDrawsTheRecordedScanpath) {
    const std::string path = write_recording(true);
    const std::string png = path + ".png";
    const std::string cmd = std::string(FOVEA_BIN_DIR) + "/fovea-view --headless --size " + std::to_string(kW) + "x" +
                            std::to_string(kH) + " --no-dof --no-markers --no-radiosity --no-glints --scanpath " +
                            path + " --out " + png + " 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const Image im = read_png(png);
    const Rendered ref = render(&kPath); // the same camera
    for (size_t k = 0; k < kVisible; ++k) {
        const glm::vec2 px = project(ref.cam, kPath.fixations[k].world);
        EXPECT_TRUE(is_fixation_red(im.at(int(px.x), int(px.y)))) << k;
    }
    std::filesystem::remove(path);
    std::filesystem::remove(png);
}

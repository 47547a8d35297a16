// The new effects on real GL (Mesa llvmpipe): chroma key against a frame
// with a known matte, exposure adaptation, after-images, head coupling and
// stereo.
#include "chroma_key.h"
#include "frame_renderer.h"
#include "gaze_effects.h"
#include "gl_test_util.h"
#include "head_pose.h"
#include "readback.h"
#include "scene_room.h"
#include "png_io.h"
#include "self_view.h"
#include "video_frames.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

using namespace fovea::render;
using fovea::render::test::context;

namespace {

constexpr int W = 320, H = 180;

// Radiosity bakes go to the build tree, not the user's cache.
const bool kCache = (setenv("XDG_CACHE_HOME", FOVEA_BIN_DIR "/../test-cache", 0), true);

std::vector<float> read_rgba(const Framebuffer& fb) {
    const int w = fb.width(), h = fb.height();
    std::vector<float> gl(static_cast<size_t>(w) * h * 4), out(gl.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb.id());
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, gl.data());
    for (int y = 0; y < h; ++y) // top row first
        std::copy_n(&gl[static_cast<size_t>(h - 1 - y) * w * 4], w * 4, &out[static_cast<size_t>(y) * w * 4]);
    return out;
}

double mean_luma(const Image& im) {
    double s = 0;
    for (size_t i = 0; i < im.rgb.size(); i += 3) s += 0.2126 * im.rgb[i] + 0.7152 * im.rgb[i + 1] + 0.0722 * im.rgb[i + 2];
    return s / (im.rgb.size() / 3);
}

struct Rig {
    RoomScene scene;
    FrameRenderer fr{W, H};
    Camera cam = scene.camera_at(0, static_cast<float>(W) / H);
    void draw(const Camera& c) {
        fr.draw_scene(scene, c);
        fr.copy_scene_to_output();
    }
};

} // namespace

TEST(ChromaKeyGl, MatteAndSpillAgainstAKnownMatte) {
    context();
    for (KeyColour key : {KeyColour::Blue, KeyColour::Green}) {
        const SyntheticKeyFrame truth = make_key_test_frame(320, 400, 0.7, key);
        SelfView sv(default_key(key));
        sv.key(truth.frame);
        const KeyQuality q = key_quality(read_rgba(sv.keyed_fb()), truth, key);
        // Requirements: the matte is right nearly everywhere, soft edges are
        // within a fifth of the truth on average, at least 80 % of the visible
        // drape light on the person's rim is removed, and the person keeps
        // its colour (mean error under 0.05; what is left is spill too faint
        // to tint: the key channel stays below the other two).
        EXPECT_LT(q.matte_mae, 0.01);
        EXPECT_LT(q.edge_mae, 0.2);
        EXPECT_GT(q.spill_in, 0.01) << "the test frame must carry spill to remove";
        EXPECT_LT(q.spill_out, 0.2 * q.spill_in);
        EXPECT_LT(q.colour_mae, 0.05);
        std::printf("key %s: matte MAE %.4f, edge MAE %.4f, spill %.4f -> %.4f, colour MAE %.4f\n",
                    key == KeyColour::Blue ? "blue" : "green", q.matte_mae, q.edge_mae, q.spill_in, q.spill_out,
                    q.colour_mae);
    }
}

namespace {

// BT.601 limited-range encoder, the inverse of what cameras and ffmpeg's
// yuv420p do (written here independently of the renderer's decoder).
void rgb_to_yuv(const float* c, float& y, float& u, float& v) {
    const float yl = 0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2];
    y = 16 + 219 * yl;
    u = 128 + 224 * (c[2] - yl) / 1.772f;
    v = 128 + 224 * (c[0] - yl) / 1.402f;
}
uint8_t byte(float x) { return static_cast<uint8_t>(std::clamp(std::lround(x), 0L, 255L)); }

// Y4M 4:2:0 of one frame (chroma averaged over 2x2), twice, at 10 fps.
std::string write_y4m(const Image& im, const std::string& path) {
    const int w = im.width, h = im.height, cw = (w + 1) / 2, ch = (h + 1) / 2;
    std::string yp(static_cast<size_t>(w) * h, 0), up(static_cast<size_t>(cw) * ch, 0), vp = up;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float Y, U, V;
            rgb_to_yuv(im.at(x, y), Y, U, V);
            yp[static_cast<size_t>(y) * w + x] = static_cast<char>(byte(Y));
        }
    for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x) {
            float su = 0, sv = 0;
            int n = 0;
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const int px = std::min(2 * x + dx, w - 1), py = std::min(2 * y + dy, h - 1);
                    float Y, U, V;
                    rgb_to_yuv(im.at(px, py), Y, U, V);
                    su += U, sv += V, ++n;
                }
            up[static_cast<size_t>(y) * cw + x] = static_cast<char>(byte(su / n));
            vp[static_cast<size_t>(y) * cw + x] = static_cast<char>(byte(sv / n));
        }
    std::ofstream f(path, std::ios::binary);
    f << "YUV4MPEG2 W" << w << " H" << h << " F10:1 Ip A1:1 C420jpeg\n";
    for (int k = 0; k < 2; ++k) f << "FRAME\n" << yp << up << vp;
    return path;
}

// Packed YUYV (4:2:2) of one frame, as a V4L2 camera delivers it, rows padded to `stride`.
std::vector<uint8_t> yuyv_of(const Image& im, size_t stride) {
    std::vector<uint8_t> out(stride * im.height, 0);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; x += 2) {
            float Y0, U0, V0, Y1, U1, V1;
            rgb_to_yuv(im.at(x, y), Y0, U0, V0);
            rgb_to_yuv(im.at(std::min(x + 1, im.width - 1), y), Y1, U1, V1);
            uint8_t* p = &out[y * stride + static_cast<size_t>(x) * 2];
            p[0] = byte(Y0), p[1] = byte((U0 + U1) / 2), p[2] = byte(Y1), p[3] = byte((V0 + V1) / 2);
        }
    return out;
}

} // namespace

TEST(ChromaKeyGl, VideoPathsKeepTheMatte) {
    // The keyer behind each video source the machine can run: the generated
    // test sequence as `--video test` delivers it, the same frame through a
    // Y4M file (4:2:0: chroma at half resolution blurs the key's edges) and
    // through the YUYV decoder a V4L2 camera's frames take (4:2:2). The V4L2
    // ioctls themselves need a camera (none here): only their refusals are
    // tested. Bounds: the 4:4:4 bounds above, relaxed for chroma subsampling.
    context();
    const KeyColour key = KeyColour::Blue;
    const SyntheticKeyFrame truth = make_key_test_frame(320, 400, 0.7, key);
    auto measure = [&](const Image& frame) {
        SelfView sv(default_key(key));
        sv.key(frame);
        return key_quality(read_rgba(sv.keyed_fb()), truth, key);
    };
    Image got;
    auto test_seq = make_video_source("test", key);
    ASSERT_TRUE(test_seq->frame(0.7, got));
    ASSERT_TRUE(got.same_size(truth.frame));
    EXPECT_EQ(got.rgb, truth.frame.rgb) << "--video test is the generated frame with the known matte";
    const std::string path = write_y4m(truth.frame, ::testing::TempDir() + "/fovea_key_test.y4m");
    auto y4m = make_video_source("y4m:" + path, key);
    ASSERT_TRUE(y4m->frame(0.0, got));
    ASSERT_TRUE(got.same_size(truth.frame));
    const KeyQuality qy = measure(got);
    const std::vector<uint8_t> packed = yuyv_of(truth.frame, 320 * 2 + 64);
    decode_yuyv(packed.data(), 320, 400, 320 * 2 + 64, got);
    const KeyQuality qv = measure(got);
    for (auto [name, q] : {std::pair{"y4m 4:2:0", qy}, {"yuyv 4:2:2", qv}}) {
        std::printf("%s: matte MAE %.4f, edge MAE %.4f, spill %.4f -> %.4f, colour MAE %.4f\n", name, q.matte_mae,
                    q.edge_mae, q.spill_in, q.spill_out, q.colour_mae);
        EXPECT_LT(q.matte_mae, 0.02) << name;
        EXPECT_LT(q.edge_mae, 0.3) << name;
        EXPECT_LT(q.spill_out, 0.2 * q.spill_in) << name;
        EXPECT_LT(q.colour_mae, 0.06) << name;
    }
    std::remove(path.c_str());
    // V4L2 without a camera: a missing device and a device that is no camera are refused by name.
    try {
        make_video_source("v4l2:/nonexistent/video9", key);
        FAIL() << "opened a missing camera";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("cannot open camera /nonexistent/video9"), std::string::npos) << e.what();
    }
    try {
        make_video_source("v4l2:/dev/null", key);
        FAIL() << "/dev/null accepted as a camera";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/null: the camera does not offer YUYV"), std::string::npos) << e.what();
    }
}

TEST(GazeEffectsGl, ExposureBrightensWhereTheGazeIsDark) {
    context();
    Rig rig;
    auto adapted = [&](glm::vec2 gaze) {
        GazeEffectSettings s;
        s.exposure = true;
        GazeEffects fx(W, H, s);
        Image last;
        for (int i = 0; i < 60; ++i) { // 1 s at 60 Hz: 2.5 tau
            rig.fr.draw_scene(rig.scene, rig.cam);
            rig.fr.scale_scene(static_cast<float>(
                fx.update_exposure(rig.fr.scene_colour(), gaze, 1.0 / 60, rig.fr.px_per_deg(rig.cam))));
            rig.fr.copy_scene_to_output();
        }
        return std::make_pair(fx.exposure(), mean_luma(read_framebuffer(rig.fr.output())));
    };
    const auto [e_window, l_window] = adapted({0.86f, 0.25f}); // the bright daylight window
    const auto [e_shelf, l_shelf] = adapted({0.03f, 0.55f});   // the dim bookshelf
    EXPECT_GT(e_shelf, 1.5 * e_window);
    EXPECT_GT(l_shelf, l_window) << "looking into the dark brightens the frame";
    EXPECT_LT(e_window, 1.0) << "the window is brighter than the key: exposure below 1";
    // Off by default: exposure 1 and the frame untouched.
    GazeEffects off(W, H, GazeEffectSettings{});
    rig.draw(rig.cam);
    const Image before = read_framebuffer(rig.fr.output());
    EXPECT_EQ(off.update_exposure(rig.fr.scene_colour(), {0.5f, 0.5f}, 0.1, 10), 1.0);
    off.apply_afterimages(rig.fr.output_texture(), rig.fr.output(), {0.5f, 0.5f}, 0.1);
    EXPECT_EQ(read_framebuffer(rig.fr.output()).rgb, before.rgb);
}

TEST(GazeEffectsGl, AfterImagesAreNegativeGhostsOfTheLastFixation) {
    context();
    Rig rig;
    GazeEffectSettings s;
    s.afterimages = true;
    GazeEffects fx(W, H, s);
    const glm::vec2 a{0.5f, 0.36f}, b{0.3f, 0.55f}; // the painting, then lower left
    rig.draw(rig.cam);
    const Image plain = read_framebuffer(rig.fr.output());
    // A still gaze on a still scene changes nothing.
    for (int i = 0; i < 90; ++i) {
        rig.draw(rig.cam);
        fx.apply_afterimages(rig.fr.output_texture(), rig.fr.output(), a, 1.0 / 60);
    }
    const Image still = read_framebuffer(rig.fr.output());
    double worst = 0;
    for (size_t i = 0; i < plain.rgb.size(); ++i) worst = std::max(worst, double(std::abs(plain.rgb[i] - still.rgb[i])));
    EXPECT_LT(worst, 3.0 / 255) << "fixating a still scene must not change it";
    // Jump: the frame right after shows I + s (I - A), A the image seen from a.
    rig.draw(rig.cam);
    fx.apply_afterimages(rig.fr.output_texture(), rig.fr.output(), b, 1.0 / 60);
    const Image ghost = read_framebuffer(rig.fr.output());
    // Predicted difference: s * (L(x) - L(x - b + a)), L the frame low-passed
    // like the quarter-resolution retina (4x4 box), in the unclipped mid-tones.
    Image low(W, H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int k = 0; k < 3; ++k) {
                double sum = 0;
                int c = 0;
                for (int v = -2; v <= 1; ++v)
                    for (int u = -2; u <= 1; ++u) {
                        const int px = std::clamp(x + u, 0, W - 1), py = std::clamp(y + v, 0, H - 1);
                        sum += plain.at(px, py)[k];
                        ++c;
                    }
                low.at(x, y)[k] = static_cast<float>(sum / c);
            }
    const int dx = static_cast<int>(std::lround((a.x - b.x) * W)), dy = static_cast<int>(std::lround((a.y - b.y) * H));
    double sxy = 0, sxx = 0, syy = 0;
    int n = 0;
    for (int y = 20; y < H - 20; ++y)
        for (int x = 20; x < W - 20; ++x) {
            const int sx = x + dx, sy = y + dy;
            if (sx < 2 || sy < 2 || sx >= W - 2 || sy >= H - 2) continue;
            for (int k = 0; k < 3; ++k) {
                const double i0 = plain.at(x, y)[k], g = ghost.at(x, y)[k];
                if (g <= 0.01 || g >= 0.99) continue; // clipped
                const double pred = s.afterimage_strength * (low.at(x, y)[k] - low.at(sx, sy)[k]), got = g - i0;
                sxy += pred * got;
                sxx += pred * pred;
                syy += got * got;
                ++n;
            }
        }
    ASSERT_GT(n, 10000);
    const double corr = sxy / std::sqrt(sxx * syy);
    EXPECT_GT(corr, 0.8) << "the ghost is the last fixation's image, moved with the eye, negated";
    EXPECT_GT(std::sqrt(syy / n), 0.03) << "and it is visible";
}

TEST(HeadGl, StillHeadStillImageTurnedHeadTurnedView) {
    context();
    Rig rig;
    HeadPose still;
    still.valid = true;
    rig.draw(couple_head(rig.cam, still, seat_attitude({})));
    const Image a = read_framebuffer(rig.fr.output());
    rig.draw(couple_head(rig.cam, still, seat_attitude({})));
    EXPECT_EQ(a.rgb, read_framebuffer(rig.fr.output()).rgb);
    // Turn the head 4 degrees left: the scene moves right by f_px * tan(4 deg) near the centre.
    HeadPose turned = still;
    turned.rotation = head_rotation(4, 0, 0);
    rig.draw(couple_head(rig.cam, turned, seat_attitude({})));
    const Image b = read_framebuffer(rig.fr.output());
    const double f_px = H / (2 * std::tan(rig.cam.fovy_rad / 2)), expect = f_px * std::tan(4 * 3.14159265 / 180);
    // Best horizontal shift of the central band.
    int best = 0;
    double best_err = 1e30;
    for (int s = -40; s <= 40; ++s) {
        double e = 0;
        for (int y = H / 2 - 30; y < H / 2 + 30; ++y)
            for (int x = W / 2 - 60; x < W / 2 + 60; ++x)
                for (int k = 0; k < 3; ++k) e += std::abs(b.at(x + s, y)[k] - a.at(x, y)[k]);
        if (e < best_err) best_err = e, best = s;
    }
    EXPECT_NEAR(best, expect, 1.5) << "expected a shift of " << expect << " px";
}

TEST(HeadGl, StereoHalvesDifferByDisparity) {
    // Through the binary: --stereo sbs; with ipd 0 both halves are the same image.
    auto run = [](const std::string& args, const std::string& out) {
        const std::string cmd = std::string(FOVEA_BIN_DIR) + "/fovea-view --headless --scene room --size 320x90 --no-markers --no-dof " +
                                args + " --out " + out + " > /dev/null 2>&1";
        return std::system(cmd.c_str());
    };
    const std::string p0 = ::testing::TempDir() + "/stereo0.png", p1 = ::testing::TempDir() + "/stereo1.png";
    ASSERT_EQ(run("--stereo sbs --ipd 0", p0), 0);
    ASSERT_EQ(run("--stereo sbs --ipd 0.064 --convergence 8.8", p1), 0);
    const Image z = read_png(p0), s = read_png(p1);
    ASSERT_EQ(z.width, 320);
    auto half_diff = [](const Image& im, int shift) {
        double e = 0;
        int n = 0;
        for (int y = 10; y < im.height - 10; ++y)
            for (int x = 20; x < 140; ++x, ++n)
                for (int k = 0; k < 3; ++k) e += std::abs(im.at(x, y)[k] - im.at(160 + x + shift, y)[k]);
        return e / n;
    };
    EXPECT_LT(half_diff(z, 0), 1e-6) << "ipd 0: identical eyes";
    EXPECT_GT(half_diff(s, 0), 0.01) << "ipd 64 mm: the eyes differ";
}

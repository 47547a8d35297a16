// CPU parts of the new views: exposure adaptation, head poses and stereo
// eyes, the observer's text, the font.
#include "eye_behaviour.h"
#include "font5x7.h"
#include "gaze_effects.h"
#include "gaze_source.h"
#include "head_pose.h"
#include "observer_view.h"
#include "self_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

using namespace fovea::render;

TEST(Exposure, AdaptsInLogLuminanceWithTimeConstant) {
    ExposureFilter f(0.4);
    EXPECT_NEAR(f.update(0.1, 0), 0.1, 1e-9); // the first sample is adopted
    for (int i = 0; i < 40; ++i) f.update(0.4, 0.01); // one tau at 0.4
    // After tau, 63.2 % of the step in log luminance.
    EXPECT_NEAR(std::log(f.adapted()), std::log(0.1) + 0.632 * (std::log(0.4) - std::log(0.1)), 1e-3);
    EXPECT_NEAR(f.exposure(0.4), 0.4 / f.adapted(), 1e-12);
    ExposureFilter dark(0.4);
    dark.update(1e-6, 0);
    EXPECT_DOUBLE_EQ(dark.exposure(0.4), 8.0); // clamped
}

TEST(HeadPose, AnglesRoundTripAndYawTurnsTheView) {
    const glm::vec3 a = head_angles_deg(head_rotation(12, -7, 4));
    EXPECT_NEAR(a.x, 12, 1e-3);
    EXPECT_NEAR(a.y, -7, 1e-3);
    EXPECT_NEAR(a.z, 4, 1e-3);
    Camera scene;
    scene.yaw_rad = 0.3f;
    HeadPose still;
    still.valid = true;
    const Camera c0 = couple_head(scene, still, seat_attitude({}));
    EXPECT_EQ(c0.view(), scene.view()) << "a still head leaves the scene camera alone";
    HeadPose turned = still;
    turned.rotation = head_rotation(10, 0, 0);
    const Camera c1 = couple_head(scene, turned, seat_attitude({}));
    const double deg = std::acos(glm::dot(c1.forward(), scene.forward())) * 180 / 3.14159265358979;
    EXPECT_NEAR(deg, 10, 1e-3);
    EXPECT_GT(glm::cross(scene.forward(), c1.forward()).y, 0) << "positive yaw turns left (about +y)";
    // Head translation moves the eye in the camera's own axes.
    HeadPose moved = still;
    moved.position_m = {0.1f, 0, 0};
    const Camera c2 = couple_head(scene, moved, seat_attitude({}));
    EXPECT_NEAR(glm::length(c2.position - scene.position - scene.right() * 0.1f), 0, 1e-6);
    // The seat's attitude composes before the head's (issue 9's seam).
    const Camera c3 = couple_head(scene, turned, seat_attitude({0, 0, -10}));
    EXPECT_NEAR(glm::dot(c3.forward(), scene.forward()), 1, 1e-6);
}

TEST(HeadPose, StereoEyesShareTheConvergencePlane) {
    Camera c;
    c.position = {0, 1.5f, 0};
    const Camera l = stereo_eye(c, -1, 0.064, 2.0), r = stereo_eye(c, +1, 0.064, 2.0);
    EXPECT_NEAR(glm::length(r.position - l.position), 0.064, 1e-6);
    // A point on the convergence plane projects to the same spot in both eyes; a far point does not.
    auto ndc_x = [](const Camera& e, glm::vec3 p) {
        const glm::vec4 q = e.projection() * e.view() * glm::vec4(p, 1);
        return q.x / q.w;
    };
    const glm::vec3 on_plane = c.position + c.forward() * 2.0f + c.right() * 0.3f;
    EXPECT_NEAR(ndc_x(l, on_plane), ndc_x(r, on_plane), 1e-5);
    const glm::vec3 far = c.position + c.forward() * 20.0f;
    EXPECT_GT(ndc_x(r, far), ndc_x(l, far)) << "uncrossed disparity behind the plane: right image further right";
}

TEST(HeadScript, ParsesInterpolatesAndRejects) {
    const auto s = parse_head_script("# t yaw pitch roll\n0 0 0 0\n1 10 -4 2 0.1 0 0\n", "h");
    ASSERT_EQ(s.size(), 2u);
    const glm::vec3 a = head_angles_deg(sample_head_script(s, 0.5).rotation);
    EXPECT_NEAR(a.x, 5, 1e-3);
    EXPECT_NEAR(a.y, -2, 1e-3);
    EXPECT_NEAR(sample_head_script(s, 0.5).position_m.x, 0.05f, 1e-6);
    EXPECT_NEAR(head_angles_deg(sample_head_script(s, 9).rotation).x, 10, 1e-3); // holds
    auto msg = [](const std::string& text) {
        try {
            parse_head_script(text, "bad.txt");
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(msg("0 1 2\n"), "bad.txt:1: expected t yaw pitch roll [x y z]");
    EXPECT_EQ(msg("1 0 0 0\n0 0 0 0\n"), "bad.txt:2: time goes backwards");
    EXPECT_EQ(msg("0 0 95 0\n"), "bad.txt:1: angle out of range (|yaw| <= 360, |pitch| <= 90, |roll| <= 180 degrees)");
    EXPECT_EQ(msg("0 0 x 0\n"), "bad.txt:1: not a number: 'x'");
    EXPECT_EQ(msg("# nothing\n"), "bad.txt:1: no samples");
    EXPECT_THROW(make_head_source("fixed:1,2"), std::runtime_error);
    EXPECT_THROW(make_head_source("sideways"), std::runtime_error);
    EXPECT_EQ(make_head_source("none"), nullptr);
}

TEST(ObserverText, ShowsEveryValueAndDashesForUnknown) {
    EyeBehaviour eyes({40, 22});
    for (int i = 0; i <= 30; ++i) eyes.update(i * 0.01, {0.3f, 0.4f}, true); // 300 ms steady
    ObserverFrame f;
    f.filtered = {0.3f, 0.4f};
    f.valid = true;
    f.concentration = 0.87;
    f.focus_m = 8.76;
    f.t_s = 0.3;
    f.pupil_mm = 3.25;
    f.vergence_m = 0.64;
    auto l = observer_lines(f, eyes);
    ASSERT_EQ(l.size(), 8u);
    EXPECT_EQ(l[1], "gaze 0.300 0.400");
    EXPECT_EQ(l[2], "event fixation (I-DT)");
    EXPECT_EQ(l[3], "fixation 0.30 s");
    EXPECT_EQ(l[4], "concentration 0.87");
    EXPECT_EQ(l[5], "pupil 3.25 mm");
    EXPECT_EQ(l[6], "vergence 0.64 m");
    EXPECT_EQ(l[7], "focus 8.76 m");
    f.pupil_mm = f.vergence_m = -1;
    f.event_type = 2; // the source says saccade
    f.in_saccade = true;
    l = observer_lines(f, eyes);
    EXPECT_EQ(l[2], "event saccade");
    EXPECT_EQ(l[3], "fixation -- s");
    EXPECT_EQ(l[5], "pupil -- mm");
    EXPECT_EQ(l[6], "vergence -- m");
}

TEST(GazeScript, PupilAndDepthTokensHoldUntilChanged) {
    const auto s = parse_gaze_script("0 0.5 0.5 F pupil=3.1 depth=0.7\n1 0.5 0.5 S\n2 0.5 0.5 pupil=4\n", "g");
    EXPECT_FLOAT_EQ(sample_script(s, 1.5).pupil_mm, 3.1f);
    EXPECT_FLOAT_EQ(sample_script(s, 2.5).pupil_mm, 4.0f);
    EXPECT_FLOAT_EQ(sample_script(s, 2.5).vergence_m, 0.7f);
    EXPECT_TRUE(sample_script(s, 2.5).in_saccade) << "S holds from its line on";
    EXPECT_EQ(sample_script(s, 0.5).event_type, 1);
    try {
        parse_gaze_script("0 0.5 0.5 size=3\n", "bad.txt");
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "bad.txt:1: unknown key 'size' (pupil=MM, depth=M)");
    }
    EXPECT_THROW(parse_gaze_script("0 0.5 0.5 pupil=-2\n", "bad.txt"), std::runtime_error);
}

TEST(Font, GlyphsAreDistinctAndInsideTheCell) {
    // Every printable glyph differs from every other (no table slip), and
    // only uses 7 rows.
    for (char a = 33; a < 127; ++a) {
        const uint8_t* ga = glyph_columns(a);
        for (int c = 0; c < kGlyphW; ++c) EXPECT_EQ(ga[c] & 0x80, 0) << a;
        for (char b = a + 1; b < 127; ++b) {
            const uint8_t* gb = glyph_columns(b);
            EXPECT_FALSE(std::equal(ga, ga + kGlyphW, gb)) << a << " vs " << b;
        }
    }
    EXPECT_EQ(glyph_columns('\x01'), glyph_columns('?'));
}

TEST(Video, Y4mFramesDecodeAndLoop) {
    // A 4x2 4:2:0 file with two frames: black-ish grey (Y 16) and white (Y 235), neutral chroma.
    const std::string path = ::testing::TempDir() + "/fovea_video_test.y4m";
    {
        std::ofstream f(path, std::ios::binary);
        f << "YUV4MPEG2 W4 H2 F10:1 C420jpeg\n";
        for (int y : {16, 235}) {
            f << "FRAME\n";
            f << std::string(8, static_cast<char>(y)) << std::string(2, static_cast<char>(128)) << std::string(2, static_cast<char>(128));
        }
    }
    auto v = make_video_source("y4m:" + path, KeyColour::Blue);
    Image im;
    ASSERT_TRUE(v->frame(0.0, im));
    ASSERT_EQ(im.width, 4);
    ASSERT_EQ(im.height, 2);
    EXPECT_NEAR(im.at(3, 1)[0], 0.0f, 1e-6);
    EXPECT_FALSE(v->frame(0.05, im)) << "same frame at 10 fps";
    ASSERT_TRUE(v->frame(0.1, im));
    EXPECT_NEAR(im.at(0, 0)[1], 1.0f, 1e-6);
    ASSERT_TRUE(v->frame(0.2, im)) << "loops";
    EXPECT_NEAR(im.at(0, 0)[2], 0.0f, 1e-6);
    {
        std::ofstream f(path, std::ios::binary);
        f << "YUV4MPEG2 W4 H2 F10:1 C444\nFRAME\n";
    }
    EXPECT_THROW(make_video_source("y4m:" + path, KeyColour::Blue), std::runtime_error);
    {
        std::ofstream f(path, std::ios::binary);
        f << "YUV4MPEG2 W4 H2 F10:1\nFRAME\nabc";
    }
    auto t = make_video_source("y4m:" + path, KeyColour::Blue);
    EXPECT_THROW(t->frame(0, im), std::runtime_error) << "truncated frame";
    EXPECT_THROW(make_video_source("webcam", KeyColour::Blue), std::runtime_error);
    std::remove(path.c_str());
}

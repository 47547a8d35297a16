// End to end: the real fovea-view binary renders both scenes headless and
// the images match the golden images within a FLIP/SSIM tolerance.
#include "metrics.h"
#include "png_io.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

using namespace fovea::render;

namespace {

struct RunResult {
    int rc = -1;
    std::string output;
};

RunResult run_raw(const std::string& command) {
    const std::string cmd = command + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 512> buf{};
    while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
    const int status = pclose(p);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

RunResult run(const std::string& args) { return run_raw(std::string(FOVEA_BIN_DIR) + "/fovea-view " + args); }

std::string tmp_png(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("fovea_view_test_" + std::to_string(getpid()) + "_" + name)).string();
}

// Tolerances allow for other Mesa/LLVM builds; llvmpipe here is bit-exact.
void expect_matches_golden(const std::string& args, const std::string& golden) {
    const std::string out = tmp_png(golden);
    const RunResult r = run(args + " --out " + out);
    ASSERT_EQ(r.rc, 0) << r.output;
    EXPECT_NE(r.output.find("GL errors: none"), std::string::npos) << r.output;
    const Image got = read_png(out), want = read_png(std::string(FOVEA_SOURCE_DIR) + "/tests/render/golden/" + golden);
    ASSERT_TRUE(got.same_size(want));
    const ErrorReport e = compare_images(want, got, 13.6, Disk{});
    EXPECT_LT(e.frame.flip, 0.01) << golden;
    EXPECT_LT(e.frame.one_minus_ssim, 0.01) << golden;
    std::filesystem::remove(out);
}

} // namespace

TEST(Golden, RoomHeadless) {
    expect_matches_golden("--headless --scene room --size 320x180 --gaze fixed:0.5,0.36", "room_320x180.png");
}

TEST(Golden, TerrainHeadless) {
    expect_matches_golden("--headless --scene terrain --size 320x180 --gaze fixed:0.5,0.6 --frames 3", "terrain_320x180.png");
}

// Writes `text` to a temporary file and returns its path.
std::string tmp_text(const std::string& name, const std::string& text) {
    const std::string p = tmp_png(name);
    FILE* f = std::fopen(p.c_str(), "w");
    if (f) {
        std::fputs(text.c_str(), f);
        std::fclose(f);
    }
    return p;
}

const char* const kJumpScript = "0 0.50 0.36 F pupil=3.4 depth=8.5\n1.2 0.50 0.37 F\n1.22 0.30 0.60 S\n"
                                "1.25 0.30 0.62 F pupil=3.1 depth=1.8\n2.0 0.30 0.62\n";

TEST(Golden, RoomWithoutRadiosityOrGlints) {
    expect_matches_golden("--headless --scene room --size 320x180 --gaze fixed:0.5,0.36 --no-radiosity --no-glints",
                          "room_direct_320x180.png");
}

TEST(Golden, RoomRadiosityWithoutGlints) {
    expect_matches_golden("--headless --scene room --size 320x180 --gaze fixed:0.5,0.36 --no-glints",
                          "room_radiosity_320x180.png");
}

TEST(Golden, ObserverViewText) {
    const std::string gaze = tmp_text("jump.txt", kJumpScript), obs = tmp_png("obs_text.png");
    const RunResult r = run("--headless --scene room --size 320x180 --frames 80 --gaze script:" + gaze +
                            " --observer-out " + obs);
    ASSERT_EQ(r.rc, 0) << r.output;
    const Image got = read_png(obs), want = read_png(std::string(FOVEA_SOURCE_DIR) + "/tests/render/golden/observer_320x180.png");
    ASSERT_TRUE(got.same_size(want));
    EXPECT_LT(compare_images(want, got, 13.6, Disk{}).frame.flip, 0.01);
    std::filesystem::remove(gaze);
    std::filesystem::remove(obs);
}

TEST(Golden, ExposureAdaptedToTheShelf) {
    expect_matches_golden("--headless --scene room --size 320x180 --frames 40 --gaze fixed:0.04,0.55 --exposure",
                          "exposure_shelf_320x180.png");
}

TEST(Golden, AfterImageAfterASaccade) {
    const std::string gaze = tmp_text("jump2.txt", kJumpScript);
    expect_matches_golden("--headless --scene room --size 320x180 --frames 76 --no-dof --afterimages --gaze script:" + gaze,
                          "afterimage_320x180.png");
    std::filesystem::remove(gaze);
}

TEST(Golden, ChromaKeySelfView) {
    expect_matches_golden("--headless --scene room --size 320x180 --frames 3 --video test --gaze fixed:0.43,0.42",
                          "selfview_320x180.png");
}

TEST(Golden, HeadCoupledStereo) {
    const std::string head = tmp_text("head.txt", "0 0 0 0\n0.5 8 -2 1 0.05 0 0\n");
    expect_matches_golden("--headless --scene room --size 320x180 --frames 31 --stereo sbs --convergence 8.8 "
                          "--gaze fixed:0.5,0.36 --head script:" + head,
                          "stereo_head_320x180.png");
    std::filesystem::remove(head);
}

TEST(Golden, ObserverViewHeadless) {
    const std::string gaze = tmp_png("gaze.txt"), out = tmp_png("observer.png"), subj = tmp_png("subj.png");
    FILE* f = std::fopen(gaze.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs("0 0.3 0.4 F\n0.3 0.3 0.4 S\n0.35 0.7 0.6 F\n1.0 0.7 0.6\n", f);
    std::fclose(f);
    const RunResult r = run("--headless --scene room --size 320x180 --frames 40 --gaze script:" + gaze +
                            " --observer-out " + out + " --out " + subj);
    ASSERT_EQ(r.rc, 0) << r.output;
    const Image obs = read_png(out), sub = read_png(subj);
    // The observer view differs from the subject view (overlays, dimmed frame).
    EXPECT_GT(compare_images(sub, obs, 13.6, Disk{}).frame.flip, 0.01);
    std::filesystem::remove(gaze);
    std::filesystem::remove(out);
    std::filesystem::remove(subj);
}

TEST(Cli, BadArgumentsFailClearly) {
    RunResult r = run("--headless --gaze fixed:nope");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.output.find("fixed:X,Y"), std::string::npos) << r.output;
    r = run("--headless --size 10x");
    EXPECT_NE(r.rc, 0);
    r = run("--headless --head fixed:0,95,0");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.output.find("fixed:YAW,PITCH,ROLL"), std::string::npos) << r.output;
    r = run("--headless --scene terrain --video test");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.output.find("--scene room"), std::string::npos) << r.output;
    r = run("--headless --video y4m:/nonexistent.y4m");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.output.find("cannot open video"), std::string::npos) << r.output;
    r = run("--headless --scene terrain --dem /nonexistent.dem");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.output.find("cannot open DEM"), std::string::npos) << r.output;
    r = run("--headless --predict 20"); // prediction comes from the daemon's gaze.predicted
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.output.find("need --gaze daemon"), std::string::npos) << r.output;
    r = run("--headless --stereo sbs --out-right /tmp/x.png");
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.output.find("--stereo windows"), std::string::npos) << r.output;
    r = run("--headless --stereo quad");
    EXPECT_NE(r.rc, 0);
}

TEST(Window, GlfwWindowGivesTheSameImageAsHeadless) {
    // The interactive path (GLFW window plus the observer window) under Xvfb
    // (installed by scripts/bootstrap.sh): the frame it shows must be the
    // headless frame, byte for byte on the same Mesa build.
    ASSERT_EQ(std::system("command -v xvfb-run > /dev/null"), 0) << "xvfb-run missing: run scripts/bootstrap.sh";
    const std::string win = tmp_png("window.png"), head = tmp_png("headless.png");
    const std::string args = " --scene room --size 320x180 --frames 5 --gaze fixed:0.5,0.36 --out ";
    const RunResult w = run_raw("xvfb-run -a -s '-screen 0 640x480x24' " + std::string(FOVEA_BIN_DIR) + "/fovea-view" +
                                args + win + " --observer");
    ASSERT_EQ(w.rc, 0) << w.output;
    const RunResult h = run("--headless" + args + head);
    ASSERT_EQ(h.rc, 0) << h.output;
    const Image a = read_png(win), b = read_png(head);
    ASSERT_TRUE(a.same_size(b));
    EXPECT_LT(compare_images(b, a, 6.8, Disk{}).frame.flip, 1e-3);
    std::filesystem::remove(win);
    std::filesystem::remove(head);
}

namespace {

// Columns [x0, x0 + w) of an image.
Image crop_columns(const Image& im, int x0, int w) {
    Image out(w, im.height);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) out.at(x, y)[c] = im.at(x0 + x, y)[c];
    return out;
}

} // namespace

TEST(Window, StereoInTwoWindowsShowsEachEyeInItsOwnWindow) {
    // --stereo windows under Xvfb: the left eye's window and the right eye's
    // window (read back from each window's own back buffer) show the two
    // halves of the side-by-side frame of the same head pose; headless, the
    // two eye images (two FBOs) are those halves too.
    ASSERT_EQ(std::system("command -v xvfb-run > /dev/null"), 0) << "xvfb-run missing: run scripts/bootstrap.sh";
    const std::string l = tmp_png("win_left.png"), r = tmp_png("win_right.png"), hl = tmp_png("head_left.png"),
                      hr = tmp_png("head_right.png"), sbs = tmp_png("sbs.png");
    const std::string common = " --scene room --no-radiosity --no-glints --frames 3 --gaze fixed:0.5,0.36 "
                               "--head fixed:6,2,0 --convergence 8.8 ";
    const RunResult w = run_raw("xvfb-run -a -s '-screen 0 640x480x24' " + std::string(FOVEA_BIN_DIR) + "/fovea-view" +
                                common + "--size 160x90 --stereo windows --out " + l + " --out-right " + r);
    ASSERT_EQ(w.rc, 0) << w.output;
    EXPECT_NE(w.output.find("a window per eye"), std::string::npos) << w.output;
    const RunResult h = run("--headless" + common + "--size 160x90 --stereo windows --out " + hl + " --out-right " + hr);
    ASSERT_EQ(h.rc, 0) << h.output;
    const RunResult s = run("--headless" + common + "--size 320x90 --stereo sbs --out " + sbs);
    ASSERT_EQ(s.rc, 0) << s.output;
    const Image side = read_png(sbs), left = crop_columns(side, 0, 160), right = crop_columns(side, 160, 160);
    for (auto [file, want] : {std::pair{l, &left}, {r, &right}, {hl, &left}, {hr, &right}}) {
        const Image got = read_png(file);
        ASSERT_TRUE(got.same_size(*want)) << file;
        EXPECT_LT(compare_images(*want, got, 6.8, Disk{}).frame.flip, 1e-3) << file;
    }
    // And the eyes differ (64 mm apart), so a swapped or duplicated window would fail.
    EXPECT_GT(compare_images(left, right, 6.8, Disk{}).frame.flip, 0.01);
    for (const auto& f : {l, r, hl, hr, sbs}) std::filesystem::remove(f);
}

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

RunResult run(const std::string& args) {
    const std::string cmd = std::string(FOVEA_BIN_DIR) + "/fovea-view " + args + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 512> buf{};
    while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
    const int status = pclose(p);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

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
    r = run("--headless --scene terrain --dem /nonexistent.dem");
    EXPECT_NE(r.rc, 0);
    EXPECT_NE(r.output.find("cannot open DEM"), std::string::npos) << r.output;
}

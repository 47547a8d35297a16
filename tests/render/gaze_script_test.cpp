// Gaze script format: parsing, interpolation, and clear errors on bad input.
#include "gaze_source.h"

#include <gtest/gtest.h>

using namespace fovea::render;

TEST(GazeScript, ParsesAndInterpolates) {
    const auto s = parse_gaze_script("# comment\n0 0.2 0.4 F\n\n1.0 0.6 0.8 0.7 0.9 S  # trailing\n2 0.6 0.8\n", "g");
    ASSERT_EQ(s.size(), 3u);
    GazeState g = sample_script(s, 0.5);
    EXPECT_NEAR(g.filtered.x, 0.4f, 1e-6);
    EXPECT_NEAR(g.filtered.y, 0.6f, 1e-6);
    EXPECT_NEAR(g.raw.x, 0.45f, 1e-6); // raw defaults to filtered on line 1
    EXPECT_TRUE(g.events_known);
    EXPECT_FALSE(g.in_saccade);
    g = sample_script(s, 1.5);
    EXPECT_TRUE(g.in_saccade);
    g = sample_script(s, 99);
    EXPECT_NEAR(g.filtered.x, 0.6f, 1e-6); // holds after the end
}

TEST(GazeScript, RejectsBadInputWithLine) {
    auto msg = [](const std::string& text) {
        try {
            parse_gaze_script(text, "bad.txt");
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(msg("0 0.5 0.5\n1 0.5\n"), "bad.txt:2: expected t x y [rx ry] [F|S]");
    EXPECT_EQ(msg("0 0.5 0.5\n1 0.5 nan\n"), "bad.txt:2: not a number: 'nan'");
    EXPECT_EQ(msg("1 0.5 0.5\n0 0.5 0.5\n"), "bad.txt:2: time goes backwards");
    EXPECT_EQ(msg("0 5 0.5\n"), "bad.txt:1: coordinate outside [-1, 2] (normalized screen units)");
    EXPECT_EQ(msg("0 0.5x 0.5\n"), "bad.txt:1: not a number: '0.5x'");
    EXPECT_EQ(msg("# nothing\n"), "bad.txt:1: no samples");
    EXPECT_EQ(msg("0 1 2 3 4 5 6 7\n"), "bad.txt:1: too many fields (expected t x y [rx ry] [F|S])");
}

TEST(GazeSpec, FixedAndErrors) {
    auto g = make_gaze_source("fixed:0.25,0.75")->poll(0);
    EXPECT_FLOAT_EQ(g.filtered.x, 0.25f);
    EXPECT_FLOAT_EQ(g.filtered.y, 0.75f);
    EXPECT_THROW(make_gaze_source("fixed:0.25"), std::runtime_error);
    EXPECT_THROW(make_gaze_source("mouse"), std::runtime_error);
    EXPECT_THROW(make_gaze_source("script:/nonexistent/file"), std::runtime_error);
}

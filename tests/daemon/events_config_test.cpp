// [events] stimulus = "still" | "moving" picks the cross-validated detector
// setting (EventDetectorParams{} or ::moving_stimuli(), docs/accuracy.md §4);
// anything else is refused with the file, line and key.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "config.h"
#include "graph/stage_params.h"

using namespace fovea;

namespace {

EventDetectorParams params_of(const std::string& toml) { return event_params(parse_config(toml, "t.toml")); }

} // namespace

TEST(EventsConfig, StimulusSelectsTheCrossValidatedSetting) {
    const EventDetectorParams still = EventDetectorParams{}, moving = EventDetectorParams::moving_stimuli();
    ASSERT_NE(still.pursuit_dps, moving.pursuit_dps); // the two settings differ where it matters
    for (const char* toml : {"", "[events]\n", "[events]\nstimulus = \"still\"\n"}) {
        const EventDetectorParams p = params_of(toml);
        EXPECT_EQ(p.pursuit_dps, still.pursuit_dps) << toml;
        EXPECT_EQ(p.min_pursuit_ms, still.min_pursuit_ms) << toml;
        EXPECT_EQ(p.noise_factor, still.noise_factor) << toml;
        EXPECT_EQ(p.pso_factor, still.pso_factor) << toml;
    }
    const EventDetectorParams p = params_of("[events]\nstimulus = \"moving\"\ndelay_ms = 80\neye = \"left\"\n");
    EXPECT_EQ(p.pursuit_dps, moving.pursuit_dps);
    EXPECT_EQ(p.min_pursuit_ms, moving.min_pursuit_ms);
    EXPECT_EQ(p.noise_factor, moving.noise_factor);
    EXPECT_EQ(p.pso_factor, moving.pso_factor);
    // The other [events] keys still apply on top of the chosen setting.
    EXPECT_EQ(p.delay_ms, 80);
    EXPECT_EQ(p.eye, EventDetectorParams::Eye::Left);
}

TEST(EventsConfig, UnknownStimulusIsRefusedWithItsLine) {
    try {
        parse_config("[events]\neye = \"average\"\nstimulus = \"fast\"\n", "t.toml");
        FAIL() << "accepted stimulus = \"fast\"";
    } catch (const std::exception& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("t.toml:3:"), std::string::npos) << what;
        EXPECT_NE(what.find("stimulus"), std::string::npos) << what;
        EXPECT_NE(what.find("moving"), std::string::npos) << what; // names the accepted values
    }
    EXPECT_THROW(parse_config("[events]\nstimulus = 3\n", "t.toml"), std::exception);
}

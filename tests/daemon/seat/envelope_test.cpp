// The envelope's verdicts and the config's limits.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "config_error.h"
#include "seat/envelope.h"
#include "seat_test_util.h"

using namespace fovea;
using fovea::test::seat_caps;
using fovea::test::seat_config;

TEST(SeatEnvelope, ConfigAskingMoreThanSixtyDegreesIsRefused) {
    try {
        seat_config("pitch_max_deg = 61\n");
        FAIL() << "accepted 61 deg";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("hard limit"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("test.toml:1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(seat_config("pitch_rate_dps = -1\n"), ConfigError);
    EXPECT_THROW(seat_config("out_of_envelope = \"maybe\"\n"), ConfigError);
    EXPECT_THROW(seat_config("pich_max_deg = 10\n"), ConfigError); // typo caught
}

TEST(SeatEnvelope, LimitsAreTheIntersectionOfConfigAndDriver) {
    SeatConfig c = seat_config("pitch_max_deg = 45\nroll_max_deg = 50\npitch_rate_dps = 200\n", seat_caps(30, 40));
    EXPECT_EQ(c.axis[0].min, -30);
    EXPECT_EQ(c.axis[0].max, 30);  // the driver's 30 wins over 45
    EXPECT_EQ(c.axis[0].max_rate, 40); // and its rate over 200
    EXPECT_EQ(c.axis[1].max, 30);
    EXPECT_EQ(c.watchdog_ms, 100); // the default
}

TEST(SeatEnvelope, ClampSaysWhat) {
    SeatConfig c = seat_config("pitch_max_deg = 20\nroll_max_deg = 10\n");
    const double in[2] = {35, -4};
    EnvelopeCheck r = check_attitude(c, in);
    EXPECT_EQ(r.verdict, EnvelopeVerdict::Clamped);
    EXPECT_EQ(r.applied[0], 20);
    EXPECT_EQ(r.applied[1], -4);
    EXPECT_NE(r.reason.find("pitch 35 -> 20"), std::string::npos) << r.reason;
    const double ok[2] = {5, 5};
    EXPECT_EQ(check_attitude(c, ok).verdict, EnvelopeVerdict::Inside);
}

TEST(SeatEnvelope, RefuseModeRefuses) {
    SeatConfig c = seat_config("roll_max_deg = 10\nout_of_envelope = \"refuse\"\n");
    const double in[2] = {0, 10.5};
    EnvelopeCheck r = check_attitude(c, in);
    EXPECT_EQ(r.verdict, EnvelopeVerdict::Refused);
    EXPECT_NE(r.reason.find("roll 10.5"), std::string::npos) << r.reason;
}

TEST(SeatEnvelope, NonFiniteIsRefusedEvenInClampMode) {
    SeatConfig c = seat_config("");
    for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
        const double in[2] = {0, bad};
        EnvelopeCheck r = check_attitude(c, in);
        EXPECT_EQ(r.verdict, EnvelopeVerdict::Refused);
        EXPECT_NE(r.reason.find("not a finite"), std::string::npos);
    }
}

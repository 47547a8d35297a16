// Mouse codec: relative motion integrates and clamps, absolute axes scale,
// samples come on SYN_REPORT, SYN_DROPPED discards the torn report.
#include <gtest/gtest.h>

#include <climits>
#include <cstring>
#include <vector>

#include "fovea_protocol.h"
#include "mouse/codec.h"

using namespace fovea::mouse;

namespace {
void ev(std::vector<uint8_t>& s, uint16_t t, uint16_t c, int32_t v) {
    uint8_t b[kEventBytes];
    encode_event(t, c, v, 1'000'000'000, b);
    s.insert(s.end(), b, b + kEventBytes);
}
} // namespace

TEST(MouseCodec, RelativeMotionIntegratesAndClamps) {
    Decoder d(1920, 1080);
    std::vector<uint8_t> s;
    ev(s, EV_REL, REL_X, 10);
    ev(s, EV_REL, REL_Y, -20);
    ev(s, EV_SYN, SYN_REPORT, 0);
    ev(s, EV_REL, REL_X, 100000);
    ev(s, EV_SYN, SYN_REPORT, 0);
    ev(s, EV_SYN, SYN_REPORT, 0); // no change: no sample
    std::vector<Pointer> out;
    // Feed in odd-sized pieces: partial events must be kept.
    for (size_t i = 0; i < s.size(); i += 7)
        d.feed(std::span(s).subspan(i, std::min<size_t>(7, s.size() - i)), [&](const Pointer& p) { out.push_back(p); });
    ASSERT_EQ(out.size(), 2u);
    EXPECT_DOUBLE_EQ(out[0].x_px, 970);
    EXPECT_DOUBLE_EQ(out[0].y_px, 520);
    EXPECT_DOUBLE_EQ(out[1].x_px, 1919);
    EXPECT_EQ(out[0].t_event_ns, 1'000'000'000);
}

TEST(MouseCodec, AbsoluteAxesScaleAndDroppedReportsAreDiscarded) {
    Decoder d(1000, 500, AbsRange{0, 4000}, AbsRange{0, 1000});
    std::vector<uint8_t> s;
    ev(s, EV_ABS, ABS_X, 2000);
    ev(s, EV_ABS, ABS_Y, 250);
    ev(s, EV_SYN, SYN_REPORT, 0);
    ev(s, EV_ABS, ABS_X, 4000);
    ev(s, EV_SYN, SYN_DROPPED, 0);
    ev(s, EV_SYN, SYN_REPORT, 0);
    std::vector<Pointer> out;
    d.feed(s, [&](const Pointer& p) { out.push_back(p); });
    ASSERT_EQ(out.size(), 1u);
    EXPECT_DOUBLE_EQ(out[0].x_px, 500);
    EXPECT_DOUBLE_EQ(out[0].y_px, 125);
    EXPECT_EQ(d.dropped_reports(), 1u);
}

// Issue 11 (UBSan: signed overflow): a full-range axis overflowed int32 in
// v - min and max - min, putting the centre of the axis at the screen's edge.
TEST(MouseCodec, FullRangeAbsoluteAxisScalesWithoutOverflow) {
    Decoder d(1000, 500, AbsRange{INT32_MIN, INT32_MAX}, AbsRange{INT32_MIN, INT32_MAX});
    std::vector<uint8_t> s;
    ev(s, EV_ABS, ABS_X, 0);
    ev(s, EV_ABS, ABS_Y, INT32_MIN);
    ev(s, EV_SYN, SYN_REPORT, 0);
    ev(s, EV_ABS, ABS_X, INT32_MAX);
    ev(s, EV_SYN, SYN_REPORT, 0);
    std::vector<Pointer> out;
    d.feed(s, [&](const Pointer& p) { out.push_back(p); });
    ASSERT_EQ(out.size(), 2u);
    EXPECT_NEAR(out[0].x_px, 500, 1e-6);
    EXPECT_DOUBLE_EQ(out[0].y_px, 0);
    EXPECT_DOUBLE_EQ(out[1].x_px, 999);
}

// Issue 11 (UBSan): an event time past int64 nanoseconds overflowed; it is no time now.
TEST(MouseCodec, EventTimesOutOfRangeAreNoTime) {
    EXPECT_EQ(event_time_ns(1, 500000), 1'500'000'000);
    EXPECT_EQ(event_time_ns(INT64_MAX / 1'000'000'000 - 1, 999999), (INT64_MAX / 1'000'000'000 - 1) * 1'000'000'000 + 999'999'000);
    EXPECT_EQ(event_time_ns(INT64_MAX, 0), FOVEA_TIME_NONE);
    EXPECT_EQ(event_time_ns(-1, 0), FOVEA_TIME_NONE);
    EXPECT_EQ(event_time_ns(0, 1'000'000), FOVEA_TIME_NONE);
    EXPECT_EQ(event_time_ns(0, -1), FOVEA_TIME_NONE);

    input_event raw{};
    raw.input_event_sec = decltype(raw.input_event_sec)(INT64_MAX);
    raw.input_event_usec = 999999;
    raw.type = EV_REL, raw.code = REL_X, raw.value = 5;
    std::vector<uint8_t> s(kEventBytes);
    std::memcpy(s.data(), &raw, kEventBytes);
    ev(s, EV_SYN, SYN_REPORT, 0);
    Decoder d(100, 100);
    std::vector<Pointer> out;
    d.feed(std::span(s).first(kEventBytes), [&](const Pointer& p) { out.push_back(p); });
    d.feed(std::span(s).subspan(kEventBytes), [&](const Pointer& p) { out.push_back(p); });
    ASSERT_EQ(out.size(), 1u);
    EXPECT_DOUBLE_EQ(out[0].x_px, 55);
}

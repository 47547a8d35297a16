// The probe's rate estimate on stamp sequences with known truth: a steady
// device, a device that went silent, a reader that stalled while the kernel
// kept the bytes, both at once, a slow device, and a device clock reset.
#include <gtest/gtest.h>

#include "probe_rate.h"

using namespace fovea::sim;

namespace {
constexpr int64_t kPeriod = 4'166'667; // 240 Hz

// n records from t0 at the 240 Hz period.
void steady(std::vector<int64_t>& t, int64_t t0, int n, int64_t period = kPeriod) {
    for (int i = 0; i < n; ++i) t.push_back(t0 + i * period);
}
// The reader was stalled until `until`: every record sent in the meantime
// is read then, 10 us apart (one read, then the decoder's next records).
void read_late(std::vector<int64_t>& t, size_t from, int64_t until) {
    for (size_t i = from; i < t.size() && t[i] < until + int64_t(i - from) * 10'000; ++i)
        t[i] = until + int64_t(i - from) * 10'000;
}
} // namespace

TEST(ProbeRate, SteadyDeviceOnTheHostClock) {
    std::vector<int64_t> t;
    steady(t, 0, 240);
    Rate r = streaming_rate(t, false, 240);
    EXPECT_NEAR(r.hz, 240, 0.5);
    EXPECT_EQ(r.outages, 0);
    EXPECT_STREQ(r.clock, "host");
}

TEST(ProbeRate, ASilentDeviceIsAnOutageNotASlowRate) {
    std::vector<int64_t> t;
    steady(t, 0, 72);                     // 0.3 s
    steady(t, t.back() + 300'000'000, 168); // silent 0.3 s, then 0.7 s
    Rate r = streaming_rate(t, false, 240);
    EXPECT_NEAR(r.hz, 240, 1);
    EXPECT_EQ(r.outages, 1);
    EXPECT_NEAR(r.outage_s, 0.3, 0.01);
}

TEST(ProbeRate, AStalledReadersBacklogIsTimeTheDeviceStreamed) {
    std::vector<int64_t> t;
    steady(t, 0, 240);
    read_late(t, 60, t[60] + 500'000'000); // 0.5 s without a read, then the backlog at once
    Rate r = streaming_rate(t, false, 240);
    EXPECT_NEAR(r.hz, 240, 5) << "the device sent every record at 240 Hz";
    EXPECT_EQ(r.outages, 0);
}

TEST(ProbeRate, ASilenceInsideAReaderStallIsStillAnOutage) {
    // The shape seen under load: the reader stalled 1.4 s, inside which the
    // device itself was silent for 0.3 s.
    std::vector<int64_t> t;
    steady(t, 0, 24);
    steady(t, t.back() + 300'000'000, 264);
    read_late(t, 10, t[10] + 1'400'000'000);
    Rate r = streaming_rate(t, false, 240);
    EXPECT_NEAR(r.hz, 240, 10);
    EXPECT_EQ(r.outages, 1);
    EXPECT_NEAR(r.outage_s, 0.3, 0.05);
}

TEST(ProbeRate, ASlowDeviceIsSlow) {
    std::vector<int64_t> t;
    steady(t, 0, 150, 1'000'000'000 / 150);
    Rate r = streaming_rate(t, false, 240);
    EXPECT_NEAR(r.hz, 150, 0.5);
    EXPECT_EQ(r.outages, 0);
}

TEST(ProbeRate, DeviceClockIgnoresReadTimesAndCountsAResetAsAnOutage) {
    std::vector<int64_t> t;
    steady(t, 5'000'000'000, 125, 4'000'000); // 250 Hz device stamps
    steady(t, 0, 125, 4'000'000);             // the device clock restarted
    Rate r = streaming_rate(t, true, 250);
    EXPECT_NEAR(r.hz, 250, 0.5);
    EXPECT_EQ(r.outages, 1);
    EXPECT_STREQ(r.clock, "device");
}

TEST(ProbeRate, TooFewRecordsGiveNoRate) {
    EXPECT_EQ(streaming_rate({}, false, 240).hz, 0);
    EXPECT_EQ(streaming_rate({42}, false, 240).hz, 0);
}

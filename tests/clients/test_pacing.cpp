// The rules of paced waits (protocol/fovea_pacing.h) on made-up record times:
// what period it learns, when it wakes, how the margin moves.
#include <gtest/gtest.h>

#include "fovea_pacing.h"

namespace {
// The C rules behind a small C++ face, so the expectations read as sentences.
struct Pacing {
    static constexpr int64_t kMinMarginNs = FOVEA_PACING_MIN_MARGIN_NS;
    fovea_pacing p{};
    void saw(uint64_t seq, int64_t t) { fovea_pacing_saw(&p, seq, t); }
    bool known() const { return fovea_pacing_known(&p); }
    int64_t period_ns() const { return p.period_ns; }
    int64_t margin_ns() const { return p.margin_ns; }
    int64_t due_ns() const { return fovea_pacing_due(&p); }
    int64_t wake_ns() const { return fovea_pacing_wake(&p); }
    int64_t give_up_ns() const { return fovea_pacing_give_up(&p); }
    void overslept() { fovea_pacing_overslept(&p); }
    void caught() { fovea_pacing_caught(&p); }
};

constexpr int64_t kUs = 1000;
constexpr int64_t kPeriod = 500 * kUs; // 2 kHz

Pacing learnt(int records = 3) {
    Pacing p;
    for (int k = 0; k < records; ++k) p.saw(uint64_t(k), k * kPeriod);
    return p;
}
} // namespace

TEST(Pacing, OneRecordTellsNoRateTwoDo) {
    Pacing p;
    p.saw(0, 0);
    EXPECT_FALSE(p.known());
    p.saw(1, kPeriod);
    ASSERT_TRUE(p.known());
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.margin_ns(), kPeriod / 8);
    EXPECT_EQ(p.due_ns(), 2 * kPeriod);
    EXPECT_EQ(p.wake_ns(), 2 * kPeriod - kPeriod / 8);
}

TEST(Pacing, SeeingTheSameRecordAgainChangesNothing) {
    Pacing p = learnt();
    const int64_t due = p.due_ns();
    p.saw(2, 2 * kPeriod);
    EXPECT_EQ(p.due_ns(), due);
    EXPECT_EQ(p.period_ns(), kPeriod);
}

TEST(Pacing, SkippedRecordsCountAsThatManyPeriods) {
    Pacing p = learnt();
    p.saw(12, 12 * kPeriod); // the caller read ten at once
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.due_ns(), 13 * kPeriod);
}

TEST(Pacing, TheFirstStepsAverageThenOneLateRecordMovesPhaseAndPeriodLittle) {
    Pacing p = learnt(20); // past the averaging steps: period exact, phase on schedule
    EXPECT_EQ(p.period_ns(), kPeriod);
    p.saw(20, 20 * kPeriod + 800 * kUs); // 800 µs late
    EXPECT_EQ(p.period_ns(), kPeriod + 800 * kUs / 64);
    EXPECT_EQ(p.due_ns(), 20 * kPeriod + 800 * kUs / 8 + kPeriod + 800 * kUs / 64);
}

// Each record late by its own jitter (0 or 200 µs, alternating): the due
// time stays on the device's schedule plus the mean lateness, not the last
// record's, and the period stays the device's.
TEST(Pacing, AJitteryClockedStreamKeepsItsSchedule) {
    Pacing p;
    for (int k = 0; k < 400; ++k) p.saw(uint64_t(k), k * kPeriod + (k % 2 ? 200 * kUs : 0));
    EXPECT_NEAR(double(p.period_ns()), double(kPeriod), 0.01 * kPeriod);
    const int64_t on_schedule = 400 * kPeriod;
    EXPECT_GE(p.due_ns(), on_schedule + 50 * kUs);
    EXPECT_LE(p.due_ns(), on_schedule + 150 * kUs);
}

TEST(Pacing, APauseOrARestartIsNotARate) {
    Pacing p = learnt();
    p.saw(3, 2 * kPeriod + 2'000'000'000); // 2 s of silence
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.due_ns(), 2 * kPeriod + 2'000'000'000 + kPeriod);
    p.saw(0, 5'000'000'000); // a restarted daemon counts from 0 again
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.due_ns(), 5'000'000'000 + kPeriod);
}

TEST(Pacing, OversleepingDoublesTheMarginUpToHalfAPeriod) {
    Pacing p = learnt();
    const int64_t m0 = p.margin_ns();
    p.overslept();
    EXPECT_EQ(p.margin_ns(), 2 * m0);
    for (int i = 0; i < 10; ++i) p.overslept();
    EXPECT_EQ(p.margin_ns(), kPeriod / 2);
}

TEST(Pacing, CatchingShrinksTheMarginSlowlyDownTo20Us) {
    Pacing p = learnt();
    const int64_t m0 = p.margin_ns();
    p.caught();
    EXPECT_EQ(p.margin_ns(), m0 - m0 / 64);
    for (int i = 0; i < 1000; ++i) p.caught();
    EXPECT_EQ(p.margin_ns(), Pacing::kMinMarginNs);
}

TEST(Pacing, GivesUpAQuarterPeriodOrAMarginAfterTheDueTime) {
    Pacing p = learnt();
    EXPECT_EQ(p.give_up_ns(), p.due_ns() + kPeriod / 4); // margin 62.5 µs < period/4
    p.overslept();
    p.overslept(); // margin 250 µs = period/2
    EXPECT_EQ(p.give_up_ns(), p.due_ns() + kPeriod / 2);
}

TEST(Pacing, AFastStreamStillGetsTheMinimumMargin) {
    Pacing p;
    p.saw(0, 0);
    p.saw(1, 10 * kUs); // 100 kHz: half a period is below the floor
    EXPECT_EQ(p.margin_ns(), Pacing::kMinMarginNs);
    p.overslept();
    EXPECT_EQ(p.margin_ns(), Pacing::kMinMarginNs);
}

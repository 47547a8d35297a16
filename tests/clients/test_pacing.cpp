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
    bool worth_polling() const { return fovea_pacing_worth_polling(&p); }
    void unpolled() { fovea_pacing_unpolled(&p); }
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
    p.saw(20, 20 * kPeriod + 200 * kUs); // 200 µs late: within half a period of its slot
    EXPECT_EQ(p.period_ns(), kPeriod + 200 * kUs / 64);
    EXPECT_EQ(p.due_ns(), 20 * kPeriod + 200 * kUs / 8 + kPeriod + 200 * kUs / 64);
}

// More than half a period off its slot says nothing about the device's clock
// (a stall, a lost record): the schedule goes on as if it had been on time.
TEST(Pacing, ARecordFarOffItsSlotMovesNeitherPhaseNorPeriod) {
    Pacing p = learnt(20);
    p.saw(20, 20 * kPeriod + 800 * kUs);
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.due_ns(), 21 * kPeriod);
    p.saw(21, 21 * kPeriod); // back on schedule: an ordinary step again
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.due_ns(), 22 * kPeriod);
}

// The host stalls 50 ms; the device's backlog then arrives in a burst, each
// record stamped as it is read, and the reader sees them a few at a time.
// Taken as errors, the first would have grown the period by 50 ms / 64
// (1.28 ms for a 0.5 ms stream, so the reader slept through records for
// hundreds of periods: the milliseconds p99 of the latency bench's paced phase).
TEST(Pacing, AStallAndTheBurstAfterItLeaveThePeriodAlone) {
    Pacing p = learnt(100);
    const int64_t resumed = 100 * kPeriod + 50'000 * kUs; // 100 records were due meanwhile
    p.saw(100, resumed); // a poller sees the first on its own
    for (uint64_t k = 133; k < 200; k += 33) p.saw(k, resumed + int64_t(k - 100) * 2 * kUs);
    EXPECT_EQ(p.period_ns(), kPeriod);
    for (uint64_t k = 210; k < 220; ++k) p.saw(k, int64_t(k) * kPeriod); // the device's own schedule again
    EXPECT_EQ(p.period_ns(), kPeriod);
    EXPECT_EQ(p.due_ns(), 220 * kPeriod);
}

// Off the slot many times in a row is a new clock (a device that lost
// records for good, or changed its rate): it is learnt again. (A faster
// clock soon stamps a record before its predicted slot, which starts over
// at once.)
TEST(Pacing, OffTheSlotSixteenTimesInARowLearnsTheRateAgain) {
    Pacing p = learnt(20);
    const int64_t slow = kPeriod * 2; // the device now sends at 1 kHz
    int64_t t = 19 * kPeriod;
    uint64_t k = 20;
    for (int i = 1; i < FOVEA_PACING_RELEARN_AFTER; ++i) p.saw(k++, t += slow);
    EXPECT_EQ(p.period_ns(), kPeriod); // a burst this long would still be a burst
    p.saw(k++, t += slow);
    EXPECT_FALSE(p.known()); // the sixteenth: start over
    for (int i = 0; i < 2; ++i) p.saw(k++, t += slow);
    EXPECT_EQ(p.period_ns(), slow);
    EXPECT_EQ(p.due_ns(), t + slow);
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

// Polling for more than 200 µs a record costs more than a futex wake: such a
// margin (records too uneven) sends the waits to the futex, and each of
// those shrinks it as a catch does, so polling is tried again.
TEST(Pacing, AMarginPast200UsIsNotWorthPollingUntilItShrinksBack) {
    Pacing p = learnt();
    EXPECT_TRUE(p.worth_polling());
    p.overslept();
    p.overslept(); // 62.5 -> 250 µs
    EXPECT_FALSE(p.worth_polling());
    int waits = 0;
    while (!p.worth_polling() && waits < 100) p.unpolled(), ++waits;
    EXPECT_EQ(waits, 15); // 250 * (63/64)^15 < 200 µs
    EXPECT_LE(p.margin_ns(), FOVEA_PACING_MAX_POLL_NS);
}

TEST(Pacing, ASlowStreamStartsWithAMarginWherePollingPays) {
    Pacing p;
    p.saw(0, 0);
    p.saw(1, 4'000 * kUs); // 250 Hz: period/8 would be 500 µs
    EXPECT_EQ(p.margin_ns(), FOVEA_PACING_MAX_POLL_NS);
    EXPECT_TRUE(p.worth_polling());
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

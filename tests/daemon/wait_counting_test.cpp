// Counted waits (docs/protocol.md §4.5): the publish path makes the
// FUTEX_WAKE syscall only for announced sleepers, still wakes readers that do
// not announce (1.0's), and loses no wake-up either way.
#include <gtest/gtest.h>

#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "fovea/fovea.h"
#include "fovea_os.h"
#include "fovea_ring.h"
#include "segment.h"
#include "wait_fixture.h"

using namespace fovea;
using fovea::test::Dir;
using fovea::test::publish_at;
using fovea::test::WaitView;
using fovea::test::wait_until_sleeping;

namespace {

constexpr int64_t kStepNs = 100'000; // records 0.1 ms apart (10 kHz) in record time

} // namespace

TEST(WaitCounting, TheSegmentOffersTheWaitFileOfItsGeneration) {
    Dir d("wait");
    Segment seg(d.path, classic_streams());
    EXPECT_EQ(seg.header().wait_flags, FOVEA_SHM_WAIT_COUNTED);
    WaitView v(d.path);
    ASSERT_NE(v.w, nullptr) << "no " << d.path << "/" FOVEA_WAIT_FILE;
    EXPECT_EQ(v.w->magic, FOVEA_WAIT_MAGIC);
    EXPECT_EQ(v.w->generation, seg.header().generation);
    EXPECT_EQ(v.w->slots, FOVEA_WAIT_SLOTS);
    EXPECT_EQ(std::filesystem::status(d.path + "/" FOVEA_WAIT_FILE).permissions() & std::filesystem::perms::all,
              std::filesystem::perms(0660));
}

TEST(WaitCounting, NobodyWaitingCostsOneWakePerIntervalNotOnePerRecord) {
    Dir d("wait");
    Segment seg(d.path, classic_streams());
    for (int k = 0; k < 2000; ++k) publish_at(seg, k * kStepNs); // 200 ms of record time
    // One wake per 100 ms (the default interval) for readers that do not
    // announce: 2, where 1.0's rule made 2000.
    EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), 2u);
    seg.set_unannounced_wake_ns(1'000'000);
    for (int k = 2000; k < 3000; ++k) publish_at(seg, k * kStepNs); // 100 ms more, a wake per ms
    EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), 2u + 100u);
}

TEST(WaitCounting, IntervalZeroIs10sRuleOfAWakePerPublish) {
    Dir d("wait");
    Segment seg(d.path, classic_streams());
    seg.set_unannounced_wake_ns(0);
    for (int k = 0; k < 100; ++k) publish_at(seg, k * kStepNs);
    EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), 100u);
}

// A libfovea reader announces each sleep, so every publish it sleeps through
// is woken at once, however close together the records come.
TEST(WaitCounting, AnAnnouncedReaderIsWokenOnEveryPublish) {
    Dir d("wait");
    Segment seg(d.path, classic_streams());
    seg.mark_running();
    WaitView v(d.path);
    ASSERT_NE(v.w, nullptr);
    constexpr int kRecords = 50;
    std::atomic<int> got{0};
    std::atomic<bool> failed{false}, stop{false};
    std::thread reader([&] {
        fovea_client* c = nullptr;
        fovea_reader* r = nullptr;
        if (fovea_open(&c, d.path.c_str()) != FOVEA_OK || fovea_reader_open(c, FOVEA_STREAM_GAZE, &r) != FOVEA_OK) {
            failed = true;
            return;
        }
        fovea_gaze_sample s[8];
        while (got < kRecords && !stop) {
            if (fovea_wait(r, 20'000) != FOVEA_OK) { // a lost wake would leave it here for 200 ms slices
                std::fprintf(stderr, "fovea_wait: %s\n", fovea_last_error());
                failed = true;
                break;
            }
            size_t n = 0;
            uint64_t lost = 0;
            fovea_read_new(r, s, sizeof s, &n, &lost);
            got += int(n);
        }
        fovea_reader_close(r);
        fovea_close(c);
    });
    // No ASSERT while the reader runs: returning with it joinable would
    // terminate the binary instead of reporting.
    int k = 0;
    for (; k < kRecords && !failed; ++k) {
        // Publish only into an announced sleep, so each wake is owed.
        for (int i = 0; i < 20'000 && v.gaze() == 0 && !failed; ++i) usleep(100);
        if (failed) break;
        if (v.gaze() != 1u) {
            ADD_FAILURE() << "the reader never announced its sleep on record " << k << " (count " << v.gaze() << ")";
            break;
        }
        const uint64_t before = seg.wake_calls(FOVEA_STREAM_GAZE);
        publish_at(seg, k * kStepNs);
        EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), before + 1) << "record " << k << " did not wake the sleeper";
        for (int i = 0; i < 20'000 && got <= k && !failed; ++i) usleep(100);
    }
    if (k < kRecords) { // a failure above: end the reader's wait
        stop = true;
        publish_at(seg, k * kStepNs);
    }
    reader.join();
    EXPECT_FALSE(failed) << fovea_last_error();
    EXPECT_EQ(got, kRecords);
    EXPECT_EQ(v.gaze(), 0u) << "the reader's announcements do not balance";
}

// A 1.0 reader sleeps on notify without announcing. The first unannounced
// wake finds it, and from then on every publish wakes it, as under 1.0.
TEST(WaitCounting, ASilentSleeperGetsAWakeOnEveryPublishOnceFound) {
    Dir d("wait");
    Segment seg(d.path, classic_streams());
    const fovea_stream_desc& desc = seg.stream(FOVEA_STREAM_GAZE);
    std::atomic<pid_t> tid{0};
    std::atomic<uint64_t> cursor{0};
    std::atomic<bool> stop{false}, timed_out{false};
    std::thread legacy([&] { // protocol 1.0's futex loop, verbatim
        tid = pid_t(syscall(SYS_gettid));
        while (!stop) {
            const uint32_t seen = __atomic_load_n(&desc.notify, __ATOMIC_ACQUIRE);
            const uint64_t end = fovea_ring_write_seq(&desc);
            if (end > cursor) {
                cursor = end;
                continue;
            }
            const int64_t t0 = fovea_mono_ns();
            fovea_futex_wait(&desc.notify, seen, 20'000'000'000);
            if (fovea_mono_ns() - t0 >= 19'000'000'000) timed_out = true;
        }
    });
    while (!tid) usleep(100);
    constexpr int kRecords = 20;
    for (int k = 0; k < kRecords; ++k) {
        if (!wait_until_sleeping(tid)) { // no ASSERT: the thread must be joined first
            ADD_FAILURE() << "the 1.0 reader does not sleep";
            break;
        }
        const uint64_t before = seg.wake_calls(FOVEA_STREAM_GAZE);
        publish_at(seg, k * kStepNs); // 0.1 ms apart: all inside one unannounced interval
        EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), before + 1) << "record " << k << " left the 1.0 reader asleep";
        for (int i = 0; i < 20'000 && cursor <= uint64_t(k); ++i) usleep(100);
        EXPECT_EQ(cursor, uint64_t(k + 1));
    }
    stop = true;
    publish_at(seg, kRecords * kStepNs);
    legacy.join();
    EXPECT_FALSE(timed_out);
}

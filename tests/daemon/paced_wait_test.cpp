// fovea_wait_paced against the daemon's own Segment, in one process: it
// delivers every record in order, sleeps on a timer (unannounced, so a
// publish makes no wake-up syscall for it), falls back to the futex when the
// stream pauses, and keeps fovea_wait's timeout. The latency and CPU it buys
// are measured by `fovea bench latency` (shm_paced), not asserted here.
#include <gtest/gtest.h>

#include <sys/prctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "foundation/clock.h"
#include "fovea/fovea.h"
#include "segment.h"
#include "wait_fixture.h"

using namespace fovea;
using fovea::test::JoinOnExit;
using fovea::test::Dir;
using fovea::test::publish_at;
using fovea::test::WaitView;
using fovea::test::wait_until_sleeping;

namespace {

constexpr int64_t kMs = 1'000'000;

struct Reader {
    fovea_client* c = nullptr;
    fovea_reader* r = nullptr;
    explicit Reader(const std::string& dir) {
        if (fovea_open(&c, dir.c_str()) == FOVEA_OK) fovea_reader_open(c, FOVEA_STREAM_GAZE, &r);
    }
    ~Reader() {
        fovea_reader_close(r);
        fovea_close(c);
    }
    fovea_wait_stats stats() const {
        fovea_wait_stats st{};
        st.size = sizeof st;
        fovea_wait_paced_stats(r, &st);
        return st;
    }
};

// A private runtime folder, the daemon's Segment in it, running, and a
// libfovea gaze reader of it.
class PacedWait : public ::testing::Test {
protected:
    Dir d{"paced"};
    Segment seg{d.path, classic_streams()};
    std::unique_ptr<Reader> rd;
    void SetUp() override {
        seg.mark_running(); // libfovea attaches only to a running segment
        rd = std::make_unique<Reader>(d.path);
        ASSERT_NE(rd->r, nullptr) << fovea_last_error();
    }
    // Two records 1 s apart, the second stamped `base`, waited for and taken:
    // the reader knows the period, and the next record is due at base + 1 s.
    void learn_a_one_second_period(int64_t base) {
        publish_at(seg, base - 1000 * kMs);
        publish_at(seg, base);
        fovea_gaze_sample s[4];
        size_t n = 0;
        ASSERT_EQ(fovea_wait_paced(rd->r, 1000), FOVEA_OK) << fovea_last_error();
        ASSERT_EQ(fovea_read_new(rd->r, s, sizeof s, &n, nullptr), FOVEA_OK);
    }
};

} // namespace

// Records stamped on a 1 kHz schedule and published on it: the reader gets
// each one, in order, and learns the period from the stamps exactly.
TEST_F(PacedWait, DeliversEveryRecordInOrderAndLearnsTheRate) {
    constexpr int kRecords = 300;
    const int64_t t0 = mono_ns() + 20 * kMs;
    std::thread producer([&] {
        for (int k = 0; k < kRecords; ++k) {
            sleep_until_ns(t0 + k * kMs);
            publish_at(seg, t0 + k * kMs);
        }
    });
    JoinOnExit join{producer};
    std::vector<int64_t> stamps;
    fovea_gaze_sample s[16];
    int oks = 0;
    while (int(stamps.size()) < kRecords) {
        const int res = fovea_wait_paced(rd->r, 10'000);
        ASSERT_EQ(res, FOVEA_OK) << fovea_last_error() << " after " << stamps.size() << " records";
        ++oks;
        size_t n = 0;
        uint64_t lost = 0;
        ASSERT_EQ(fovea_read_new(rd->r, s, sizeof s, &n, &lost), FOVEA_OK);
        ASSERT_EQ(lost, 0u);
        for (size_t i = 0; i < n; ++i) stamps.push_back(s[i].h.t_host_ns);
    }
    producer.join();
    for (int k = 0; k < kRecords; ++k) ASSERT_EQ(stamps[size_t(k)], t0 + k * kMs) << "record " << k;
    const fovea_wait_stats st = rd->stats();
    EXPECT_EQ(st.waits, uint64_t(oks));
    EXPECT_EQ(st.ready + st.caught + st.overslept + st.futex, st.waits);
    EXPECT_EQ(st.period_ns, kMs);
    EXPECT_GE(st.margin_ns, 20'000);
    EXPECT_LE(st.margin_ns, kMs / 2);
}

// Once the rate is known the reader sleeps on a timer until just before the
// next record is due. A record published during that sleep is found when the
// timer fires, and no announced sleeper means no wake-up syscall for it.
TEST_F(PacedWait, ATimerSleepNeedsNoWakeFromThePublisher) {
    seg.set_unannounced_wake_ns(int64_t(1) << 62); // only the first publish probes for silent sleepers
    WaitView sleepers(d.path);
    ASSERT_NE(sleepers.w, nullptr);
    // Two records 1 s apart, the second stamped 50 ms ahead: the next is due
    // 1 s after it, so the reader's timer sleeps ~0.9 s, well past the publish.
    const int64_t base = mono_ns() + 50 * kMs;
    ASSERT_NO_FATAL_FAILURE(learn_a_one_second_period(base));
    const uint64_t wakes = seg.wake_calls(FOVEA_STREAM_GAZE);
    std::atomic<bool> done{false};
    std::atomic<int> res{1};
    std::atomic<pid_t> tid{0};
    std::atomic<long> slack{0};
    std::thread reader([&] {
        tid = pid_t(syscall(SYS_gettid));
        res = fovea_wait_paced(rd->r, 5000);
        slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
        done = true;
    });
    while (!tid) usleep(100);
    EXPECT_TRUE(wait_until_sleeping(tid)) << "the reader does not sleep"; // no ASSERT: reader is joinable
    EXPECT_FALSE(done);
    EXPECT_EQ(sleepers.gaze(), 0u) << "a timer sleep must not be announced";
    publish_at(seg, base + 1000 * kMs);
    EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), wakes) << "the publish made a wake-up syscall";
    reader.join();
    ASSERT_EQ(res.load(), FOVEA_OK) << fovea_last_error();
    const fovea_wait_stats st = rd->stats();
    EXPECT_EQ(st.overslept, 1u);
    EXPECT_EQ(st.futex, 0u);
    EXPECT_EQ(slack.load(), 1000) << "the timer sleeping thread keeps the default 50 µs timer slack";
}

// A record published while the reader polls for it (here 100 ms after it was
// due) owes it nothing either: a polling reader is not announced.
TEST_F(PacedWait, ARecordFoundWhilePollingOwesNoWake) {
    seg.set_unannounced_wake_ns(int64_t(1) << 62); // only the first publish probes for silent sleepers
    WaitView sleepers(d.path);
    ASSERT_NE(sleepers.w, nullptr);
    const int64_t base = mono_ns() + 20 * kMs;
    // The reader polls from just before base + 1 s until 250 ms past it.
    ASSERT_NO_FATAL_FAILURE(learn_a_one_second_period(base));
    const uint64_t wakes = seg.wake_calls(FOVEA_STREAM_GAZE);
    std::atomic<int> res{1};
    std::thread reader([&] { res = fovea_wait_paced(rd->r, 5000); });
    sleep_until_ns(base + 1100 * kMs);
    EXPECT_EQ(sleepers.gaze(), 0u) << "a polling reader is not announced";
    publish_at(seg, base + 1000 * kMs);
    EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), wakes) << "the publish made a wake-up syscall";
    reader.join();
    ASSERT_EQ(res.load(), FOVEA_OK) << fovea_last_error();
    const fovea_wait_stats st = rd->stats();
    EXPECT_EQ(st.caught, 1u);
    EXPECT_EQ(st.overslept + st.futex, 0u);
}

// A stream that stops is not polled for: past the due time the reader
// announces a futex sleep, and the next record wakes it as fovea_wait's would.
TEST_F(PacedWait, APauseFallsBackToTheFutex) {
    WaitView sleepers(d.path);
    ASSERT_NE(sleepers.w, nullptr);
    const int64_t now = mono_ns();
    publish_at(seg, now - 2 * kMs);
    publish_at(seg, now - 1 * kMs); // 1 kHz, the next was due a moment ago
    fovea_gaze_sample s[4];
    size_t n = 0;
    ASSERT_EQ(fovea_wait_paced(rd->r, 1000), FOVEA_OK);
    ASSERT_EQ(fovea_read_new(rd->r, s, sizeof s, &n, nullptr), FOVEA_OK);
    std::atomic<int> res{1};
    std::thread reader([&] { res = fovea_wait_paced(rd->r, 10'000); });
    bool announced = false;
    for (int i = 0; i < 5000 && !announced; ++i) {
        announced = sleepers.gaze() == 1;
        if (!announced) usleep(1000);
    }
    EXPECT_TRUE(announced) << "the paused stream's reader never went to the futex";
    const uint64_t wakes = seg.wake_calls(FOVEA_STREAM_GAZE);
    publish_at(seg, mono_ns());
    EXPECT_EQ(seg.wake_calls(FOVEA_STREAM_GAZE), wakes + (announced ? 1 : 0));
    reader.join();
    EXPECT_EQ(res.load(), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(rd->stats().futex, 1u);
}

// The timeout holds when the next record is due after it.
TEST_F(PacedWait, TimesOutBeforeARecordDueLater) {
    const int64_t base = mono_ns() + 10 * kMs;
    publish_at(seg, base - 2000 * kMs / 4);
    publish_at(seg, base); // next due 500 ms after base
    fovea_gaze_sample s[4];
    size_t n = 0;
    ASSERT_EQ(fovea_wait_paced(rd->r, 1000), FOVEA_OK);
    ASSERT_EQ(fovea_read_new(rd->r, s, sizeof s, &n, nullptr), FOVEA_OK);
    const int64_t t0 = mono_ns();
    EXPECT_EQ(fovea_wait_paced(rd->r, 30), FOVEA_ERR_TIMEOUT);
    const int64_t took = mono_ns() - t0;
    EXPECT_GE(took, 30 * kMs);
    EXPECT_LT(took, 400 * kMs) << "it slept towards the due time instead of the timeout";
    fovea_wait_stats st{};
    st.size = 8; // a caller that knows only size + reserved is refused cleanly
    EXPECT_EQ(fovea_wait_paced_stats(rd->r, &st), FOVEA_ERR_ARGUMENT);
}

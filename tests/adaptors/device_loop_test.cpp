// The shared device loop (adaptors/common/device_loop.h) against a scripted
// adaptor and a test clock: the backoff sequence, the reset rule, bug vs
// device error, and stop within 100 ms, without sleeping.
#include <gtest/gtest.h>

#include <deque>
#include <stdexcept>
#include <thread>
#include <vector>

#include "device_loop.h"

namespace fovea {
namespace {

constexpr int64_t kMs = 1'000'000;

// What the adaptor does on its next open/run.
struct Step {
    enum Kind { OpenFails, RunFails, RunBug, RunReturns, StopInRun } kind;
    int samples = 0;    // delivered by run() before it fails or returns
    uint32_t code = 5;  // DeviceError code
};

class Scripted final : public Adaptor {
public:
    explicit Scripted(std::deque<Step> s, std::atomic<bool>& stop) : steps_(std::move(s)), stop_(stop) {}
    Capabilities capabilities() const override { return {}; }
    void open() override {
        ++opens;
        if (steps_.empty()) { // the script is over: end the loop from inside, as a stop would
            stop_ = true;
            throw DeviceError("script over", 99);
        }
        cur_ = steps_.front();
        steps_.pop_front();
        if (cur_.kind == Step::OpenFails) throw DeviceError("open failed", cur_.code);
    }
    void run(SampleSink& sink, const std::atomic<bool>&) override {
        for (int i = 0; i < cur_.samples; ++i) {
            fovea_gaze_sample s{};
            sink.gaze(s);
        }
        switch (cur_.kind) {
        case Step::RunFails: throw DeviceError("lost", cur_.code);
        case Step::RunBug: throw std::logic_error("adaptor bug");
        case Step::StopInRun: stop_ = true; return;
        default: return;
        }
    }
    void close() noexcept override { ++closes; }
    int opens = 0, closes = 0;

private:
    std::deque<Step> steps_;
    std::atomic<bool>& stop_;
    Step cur_{};
};

struct Status {
    fovea_device_state state;
    uint32_t code;
    std::string msg;
};

struct Sink final : SampleSink {
    void gaze(fovea_gaze_sample&) override { ++samples; }
    void head_pose(fovea_head_pose&) override { ++samples; }
    void status(fovea_device_state st, uint32_t code, std::string_view m) override {
        states.push_back({st, code, std::string(m)});
    }
    uint64_t samples = 0;
    std::vector<Status> states;
};

struct Obs final : DeviceLoopObserver {
    explicit Obs(const Sink& s) : sink(s) {}
    uint64_t delivered() const override { return sink.samples; }
    void opened() override { ++opened_n; }
    void retrying(Failure f, uint32_t, std::string_view, int64_t d) override {
        ++retries;
        delays_ms.push_back(d / kMs);
        bugs.push_back(f == Failure::Bug);
    }
    const Sink& sink;
    int opened_n = 0;
    std::atomic<int> retries{0};
    std::vector<int64_t> delays_ms;
    std::vector<bool> bugs;
};

// Time passes only when the loop sleeps; stop can be raised at a given time.
struct TestClock final : LoopClock {
    explicit TestClock(std::atomic<bool>& s) : stop(s) {}
    int64_t now_ns() override { return t; }
    void sleep_ns(int64_t ns) override {
        slices.push_back(ns);
        t += ns;
        if (t >= stop_at && !stop) stop = true, stopped_at = t;
    }
    std::atomic<bool>& stop;
    int64_t t = 0, stop_at = INT64_MAX, stopped_at = -1;
    std::vector<int64_t> slices;
};

struct Rig {
    std::atomic<bool> stop{false};
    Sink sink;
    Obs obs{sink};
    TestClock clock{stop};
    int run(std::deque<Step> steps) {
        adaptor = std::make_unique<Scripted>(std::move(steps), stop);
        return run_device_loop(*adaptor, sink, stop, obs, RetryPolicy{}, clock);
    }
    std::unique_ptr<Scripted> adaptor;
};

TEST(DeviceLoop, BackoffDoublesFromTenthOfASecondToFiveSeconds) {
    Rig r;
    std::deque<Step> s(8, Step{Step::OpenFails});
    int losses = r.run(s);
    // The eight failed opens, then the scripted end (a ninth DeviceError).
    EXPECT_EQ(r.obs.delays_ms, (std::vector<int64_t>{100, 200, 400, 800, 1600, 3200, 5000, 5000, 5000}));
    EXPECT_EQ(losses, 9);
    int64_t total = 0;
    for (int64_t d : r.obs.delays_ms) total += d;
    EXPECT_EQ(r.clock.t, (total - 5000) * kMs) << "the wait after the stop is cut short";
    // Each attempt: opening, then lost with the device's code; stopped at the end.
    ASSERT_EQ(r.sink.states.size(), 2u * 9 + 1);
    for (size_t i = 0; i < 8; ++i) {
        EXPECT_EQ(r.sink.states[2 * i].state, FOVEA_DEV_OPENING);
        EXPECT_EQ(r.sink.states[2 * i + 1].state, FOVEA_DEV_LOST);
        EXPECT_EQ(r.sink.states[2 * i + 1].code, 5u);
        EXPECT_EQ(r.sink.states[2 * i + 1].msg, "open failed");
    }
    EXPECT_EQ(r.sink.states.back().state, FOVEA_DEV_STOPPED);
    EXPECT_EQ(r.adaptor->closes, r.adaptor->opens) << "every open is closed";
}

TEST(DeviceLoop, ARunThatDeliveredResetsTheBackoff) {
    Rig r;
    r.run({{Step::OpenFails}, {Step::OpenFails},  // 100, 200
           {Step::RunFails, 5},                  // worked for a while: back to 100
           {Step::OpenFails},                    // 200
           {Step::RunFails, 0},                  // opened but delivered nothing: 400, no reset
           {Step::StopInRun, 3}});
    EXPECT_EQ(r.obs.delays_ms, (std::vector<int64_t>{100, 200, 100, 200, 400}));
    EXPECT_EQ(r.obs.opened_n, 3);
    EXPECT_EQ(r.sink.samples, 8u);
    EXPECT_EQ(r.sink.states.back().state, FOVEA_DEV_STOPPED);
}

TEST(DeviceLoop, ABugIsAnErrorWithItsOwnWaitAndLeavesTheDeviceBackoff) {
    Rig r;
    r.run({{Step::OpenFails}, {Step::RunBug, 2}, {Step::OpenFails}, {Step::RunReturns}, {Step::StopInRun}});
    // 100 (device), 5 s (bug), 200 (device: the bug neither reset nor doubled it), 5 s (early return).
    EXPECT_EQ(r.obs.delays_ms, (std::vector<int64_t>{100, 5000, 200, 5000}));
    EXPECT_EQ(r.obs.bugs, (std::vector<bool>{false, true, false, true}));
    std::vector<Status> errors;
    for (auto& s : r.sink.states)
        if (s.state == FOVEA_DEV_ERROR) errors.push_back(s);
    ASSERT_EQ(errors.size(), 2u);
    EXPECT_EQ(errors[0].msg, "adaptor bug");
    EXPECT_EQ(errors[1].msg, "run() returned before stop");
}

TEST(DeviceLoop, StopEndsAWaitWithinAHundredMilliseconds) {
    Rig r;
    // Reach the 5 s step (0.1+0.2+0.4+0.8+1.6+3.2 = 6.3 s of waits), stop 1.234 s into it.
    r.clock.stop_at = 6300 * kMs + 1234 * kMs;
    r.run(std::deque<Step>(100, Step{Step::OpenFails}));
    ASSERT_GE(r.clock.stopped_at, 0);
    EXPECT_LE(r.clock.t - r.clock.stop_at, 100 * kMs);
    for (int64_t s : r.clock.slices) EXPECT_LE(s, RetryPolicy{}.stop_slice_ns);
    EXPECT_EQ(r.adaptor->opens, 7) << "no open after the stop";
    EXPECT_EQ(r.sink.states.back().state, FOVEA_DEV_STOPPED);
}

TEST(DeviceLoop, BackoffPolicyIsPureArithmetic) {
    Backoff b(RetryPolicy{10, 35, 1000, 1});
    EXPECT_EQ(b.after_device_error(false), 10);
    EXPECT_EQ(b.after_device_error(false), 20);
    EXPECT_EQ(b.after_device_error(false), 35);
    EXPECT_EQ(b.after_device_error(false), 35);
    EXPECT_EQ(b.after_bug(), 1000);
    EXPECT_EQ(b.after_device_error(true), 10);
    EXPECT_EQ(b.next(), 20);
}

TEST(DeviceLoop, RealClockStopsFromAnotherThread) {
    std::atomic<bool> stop{false};
    Sink sink;
    Obs obs{sink};
    Scripted a(std::deque<Step>(1000, Step{Step::OpenFails}), stop);
    std::thread th([&] { run_device_loop(a, sink, stop, obs); });
    while (obs.retries.load() < 2) std::this_thread::yield(); // inside the 200 ms wait, or past it
    stop = true;
    th.join();
    EXPECT_EQ(sink.states.back().state, FOVEA_DEV_STOPPED);
    EXPECT_GE(a.opens, 2);
}

} // namespace
} // namespace fovea

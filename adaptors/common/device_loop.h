// The one device loop: open, run, and on failure retry with backoff, until
// stop. fovead's DeviceRunner and fovea-sim's harness (regress, capture,
// probe) both run it, so the .log/.chk regression suite exercises the
// daemon's own retry rules (docs/devices.md, "Retry rules").
//
// Rules (RetryPolicy holds the numbers):
//  - a DeviceError from open() or run() marks the device LOST (its code and
//    message) and waits the current backoff, which starts at 0.1 s and
//    doubles up to 5 s; a run that delivered samples since its open resets
//    it to 0.1 s first (the device worked for a while);
//  - any other exception is a bug in the adaptor: ERROR with its message,
//    5 s, the device backoff untouched; so is run() returning while stop is
//    still false (it would spin);
//  - stop is checked at least every 20 ms while waiting, so the loop ends
//    within 100 ms of stop (run() itself must notice stop within 100 ms).
// The clock is a seam: a test passes its own to check the waits without
// sleeping.
#pragma once

#include <atomic>
#include <cstdint>
#include <string_view>

#include "adaptor.h"

namespace fovea {

struct RetryPolicy {
    int64_t first_backoff_ns = 100'000'000;   // 0.1 s
    int64_t max_backoff_ns = 5'000'000'000;   // 5 s
    int64_t bug_backoff_ns = 5'000'000'000;   // after an unexpected exception
    int64_t stop_slice_ns = 20'000'000;       // stop is checked this often while waiting
};

// The backoff sequence, without I/O: what the loop waits after each failure.
class Backoff {
public:
    explicit Backoff(const RetryPolicy& p = {}) : p_(p), next_(p.first_backoff_ns) {}
    // A DeviceError; delivered: the run since the last open delivered samples.
    int64_t after_device_error(bool delivered);
    // An unexpected exception: the fixed bug wait; the device backoff stays.
    int64_t after_bug() const { return p_.bug_backoff_ns; }
    int64_t next() const { return next_; }

private:
    RetryPolicy p_;
    int64_t next_;
};

// Time for the loop's waits: the real CLOCK_MONOTONIC, or a test's.
class LoopClock {
public:
    virtual ~LoopClock() = default;
    virtual int64_t now_ns() = 0;
    virtual void sleep_ns(int64_t ns) = 0;
};
LoopClock& monotonic_loop_clock();

enum class Failure { Device, Bug };

// What the loop tells its owner besides the status it sends to the sink.
class DeviceLoopObserver {
public:
    virtual ~DeviceLoopObserver() = default;
    // Samples delivered so far (any counter that grows with each sample).
    virtual uint64_t delivered() const = 0;
    // open() succeeded (some devices tell what they are only once open).
    virtual void opened() {}
    // A failure, reported on the sink already; the loop now waits delay_ns.
    virtual void retrying(Failure, uint32_t /*code*/, std::string_view /*what*/, int64_t /*delay_ns*/) {}
};

// Runs a until stop: status OPENING before each open, LOST / ERROR on
// failures, STOPPED at the end, all through sink.status(). Returns the
// number of DeviceErrors (device losses and failed opens).
int run_device_loop(Adaptor& a, SampleSink& sink, const std::atomic<bool>& stop, DeviceLoopObserver& obs,
                    const RetryPolicy& policy = {}, LoopClock& clock = monotonic_loop_clock());

} // namespace fovea

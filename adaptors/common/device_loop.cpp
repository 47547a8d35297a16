#include "device_loop.h"

#include <algorithm>
#include <string>

#include "foundation/clock.h"

namespace fovea {

int64_t Backoff::after_device_error(bool delivered) {
    if (delivered) next_ = p_.first_backoff_ns; // it worked for a while: start again from the first step
    int64_t d = next_;
    next_ = std::min(next_ * 2, p_.max_backoff_ns);
    return d;
}

namespace {

class Monotonic final : public LoopClock {
public:
    int64_t now_ns() override { return mono_ns(); }
    void sleep_ns(int64_t ns) override { sleep_for_ns(ns); }
};

// Waits d, in slices short enough to notice stop.
void wait(LoopClock& c, int64_t d, const std::atomic<bool>& stop, int64_t slice) {
    int64_t end = c.now_ns() + d;
    for (int64_t now = c.now_ns(); !stop.load() && now < end; now = c.now_ns())
        c.sleep_ns(std::min(slice, end - now));
}

} // namespace

LoopClock& monotonic_loop_clock() {
    static Monotonic c;
    return c;
}

int run_device_loop(Adaptor& a, SampleSink& sink, const std::atomic<bool>& stop, DeviceLoopObserver& obs,
                    const RetryPolicy& policy, LoopClock& clock) {
    Backoff backoff(policy);
    int losses = 0;
    while (!stop.load()) {
        const uint64_t before = obs.delivered();
        Failure kind = Failure::Bug;
        uint32_t code = 0;
        std::string what;
        try {
            sink.status(FOVEA_DEV_OPENING, 0, "opening");
            a.open();
            obs.opened();
            a.run(sink, stop);
            a.close();
            if (stop.load()) break;
            what = "run() returned before stop"; // would reopen at once, forever
        } catch (const DeviceError& e) {
            kind = Failure::Device;
            code = e.code();
            what = e.what();
        } catch (const std::exception& e) { // a bug in the adaptor: report, keep serving others
            what = e.what();
        }
        a.close();
        int64_t delay = 0;
        if (kind == Failure::Device) {
            ++losses;
            delay = backoff.after_device_error(obs.delivered() != before);
            sink.status(FOVEA_DEV_LOST, code, what);
        } else {
            delay = backoff.after_bug();
            sink.status(FOVEA_DEV_ERROR, 0, what);
        }
        obs.retrying(kind, code, what, delay);
        wait(clock, delay, stop, policy.stop_slice_ns);
    }
    sink.status(FOVEA_DEV_STOPPED, 0, "stopped");
    return losses;
}

} // namespace fovea

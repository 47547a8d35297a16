// Paced waits (fovea_wait_paced): from the record times of a stream, when its
// next record is due and how early to stop sleeping for it. Pure arithmetic,
// no clock and no syscalls, so the rules are tested with made-up times.
#pragma once

#include <cstdint>

namespace fovea::client {

class Pacing {
public:
    static constexpr int64_t kMinMarginNs = 20'000;   // below this a timer wake-up is never on time
    static constexpr int64_t kMaxGapNs = 1'000'000'000; // a longer gap is a pause, not the rate

    // The newest record is seq, stamped t_ns (its t_host_ns). Learns the
    // period from the step since the last record seen (an EWMA of 1/8, so one
    // late record barely moves it); a restart (seq going back) or a pause
    // longer than kMaxGapNs starts over.
    void saw(uint64_t seq, int64_t t_ns) {
        if (have_ && seq == seq_) return;
        if (have_ && seq > seq_ && t_ns > t_ && t_ns - t_ <= kMaxGapNs) {
            const int64_t step = (t_ns - t_) / int64_t(seq - seq_);
            period_ = period_ ? period_ + (step - period_) / 8 : step;
            if (!margin_) margin_ = clamp(period_ / 8);
        }
        have_ = true;
        seq_ = seq;
        t_ = t_ns;
    }
    bool known() const { return period_ > 0; }
    int64_t period_ns() const { return period_; }
    int64_t margin_ns() const { return margin_; }
    // When the record after the newest seen is due, and until when it is
    // still worth polling for it (past that, sleep on the futex).
    int64_t due_ns() const { return t_ + period_; }
    int64_t wake_ns() const { return due_ns() - margin_; }
    int64_t give_up_ns() const { return due_ns() + (margin_ > period_ / 4 ? margin_ : period_ / 4); }
    // The timer woke us after the record was in: wake earlier next time.
    void overslept() { margin_ = clamp(margin_ * 2); }
    // The record came while we polled: creep back towards less polling.
    void caught() { margin_ = clamp(margin_ - margin_ / 16); }

private:
    // At most half a period: beyond that, polling costs more than it saves.
    int64_t clamp(int64_t m) const {
        const int64_t hi = period_ / 2 > kMinMarginNs ? period_ / 2 : kMinMarginNs;
        return m < kMinMarginNs ? kMinMarginNs : m > hi ? hi : m;
    }

    bool have_ = false;
    uint64_t seq_ = 0;
    int64_t t_ = 0;
    int64_t period_ = 0;
    int64_t margin_ = 0;
};

} // namespace fovea::client

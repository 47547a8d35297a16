// Paced waits (fovea_wait_paced): from the record times of a stream, when its
// next record is due and how early to stop sleeping for it. Pure arithmetic,
// no clock and no syscalls, so the rules are tested with made-up times.
//
// Devices are clocked: record k comes at about t0 + k * period, each one late
// by its own jitter. Predicting from the last record's stamp would carry that
// record's lateness into the next due time, so the rate and the phase are
// tracked instead: the first kAverageSteps steps give the period as a plain
// average; after that an alpha-beta filter follows phase (1/8 of each error)
// and period (1/64), and one late record barely moves either.
#pragma once

#include <cstdint>

namespace fovea::client {

class Pacing {
public:
    static constexpr int64_t kMinMarginNs = 20'000;     // below this a timer wake-up is never on time
    static constexpr int64_t kMaxGapNs = 1'000'000'000; // a longer gap is a pause, not the rate
    static constexpr uint64_t kAverageSteps = 16;

    // The newest record is seq, stamped t_ns (its t_host_ns). A restart (seq
    // going back), time going back or a pause longer than kMaxGapNs starts
    // the phase over and keeps the period.
    void saw(uint64_t seq, int64_t t_ns) {
        if (have_ && seq == seq_) return;
        if (!have_ || seq < seq_ || t_ns <= t_ || t_ns - t_ > kMaxGapNs) {
            start(seq, t_ns);
            return;
        }
        const int64_t n = int64_t(seq - seq_);
        if (seq - first_seq_ <= kAverageSteps) { // learning: the average step so far, phase = the stamp
            period_ = (t_ns - first_t_) / int64_t(seq - first_seq_);
            if (!margin_) margin_ = clamp(period_ / 8);
            seq_ = seq;
            t_ = t_ns;
            return;
        }
        const int64_t err = t_ns - (t_ + n * period_);
        t_ += n * period_ + err / 8;
        period_ += err / (64 * n);
        if (period_ <= 0) start(seq, t_ns); // a nonsense rate: learn it again
        seq_ = seq;
        margin_ = clamp(margin_);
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
    void start(uint64_t seq, int64_t t_ns) {
        have_ = true;
        seq_ = first_seq_ = seq;
        t_ = first_t_ = t_ns;
        if (period_ <= 0) period_ = margin_ = 0;
    }
    // At most half a period: beyond that, polling costs more than it saves.
    int64_t clamp(int64_t m) const {
        const int64_t hi = period_ / 2 > kMinMarginNs ? period_ / 2 : kMinMarginNs;
        return m < kMinMarginNs ? kMinMarginNs : m > hi ? hi : m;
    }

    bool have_ = false;
    uint64_t seq_ = 0, first_seq_ = 0;
    int64_t t_ = 0, first_t_ = 0; // t_: where record seq_ belongs on the device's clock
    int64_t period_ = 0;
    int64_t margin_ = 0;
};

} // namespace fovea::client

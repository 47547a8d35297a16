#include "replay_clock.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "foundation/clock.h"

namespace fovea::sim {

void ReplayClock::wrote(size_t bytes, int64_t due_ns) {
    if (!bytes) return;
    std::lock_guard l(m_);
    q_.push_back({link_, bytes, due_ns});
}

void ReplayClock::hangup() {
    std::lock_guard l(m_);
    q_.clear();
    front_taken_ = 0;
    ++link_;
    cv_.notify_all();
}

bool ReplayClock::wait_taken(const std::atomic<bool>& stop, int64_t timeout_ns) {
    int64_t end = mono_ns() + timeout_ns;
    std::unique_lock l(m_);
    while (!q_.empty()) {
        if (stop.load() || mono_ns() >= end) {
            if (std::getenv("FOVEA_SIM_DEBUG"))
                std::fprintf(stderr, "replay: %zu entries not taken (front %zu of %zu bytes, link %llu/%llu)\n", q_.size(),
                             front_taken_, q_.front().size, (unsigned long long)q_.front().link, (unsigned long long)link_);
            return false;
        }
        cv_.wait_for(l, std::chrono::milliseconds(10));
    }
    return true;
}

// One logged entry per read, stamped with its logged arrival time. Bytes the
// replayer did not register (none in a regress run) pass with the read's time.
class StampedStream final : public ByteStream {
public:
    StampedStream(std::unique_ptr<ByteStream> inner, ReplayClock& c) : inner_(std::move(inner)), c_(c) {
        std::lock_guard l(c_.m_);
        link_ = c_.link_;
    }

    size_t read(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override {
        if (buf.empty()) return 0;
        if (pending_.empty() && !fill(timeout_ms)) return 0;
        std::unique_lock l(c_.m_);
        if (c_.q_.empty() || c_.q_.front().link != link_) return hand_out(buf, pending_.size(), real_t_, t_ns);
        ReplayClock::Entry e = c_.q_.front();
        size_t want = e.size - c_.front_taken_;
        // The pty split the entry: the rest was written with it, take it too.
        while (pending_.size() < want) {
            l.unlock();
            bool more = fill(50);
            l.lock();
            if (!more) break;
        }
        size_t n = hand_out(buf, std::min(want, pending_.size()), e.due, t_ns);
        c_.front_taken_ += n;
        if (c_.front_taken_ >= e.size && !c_.q_.empty()) {
            c_.q_.pop_front();
            c_.front_taken_ = 0;
            c_.cv_.notify_all();
        }
        return n;
    }
    void write(std::span<const uint8_t> b) override { inner_->write(b); }
    bool set_rts(bool on) override { return inner_->set_rts(on); }
    void flush_input() override {
        inner_->flush_input();
        pending_.clear();
        std::lock_guard l(c_.m_); // what was written and not taken is gone
        while (!c_.q_.empty() && c_.q_.front().link == link_) c_.q_.pop_front();
        c_.front_taken_ = 0;
        c_.cv_.notify_all();
    }
    std::string describe() const override { return inner_->describe() + " (replay-stamped)"; }

private:
    bool fill(int timeout_ms) {
        uint8_t tmp[4096];
        int64_t t = 0;
        size_t n = inner_->read(tmp, timeout_ms, &t);
        if (!n) return false;
        pending_.insert(pending_.end(), tmp, tmp + n);
        real_t_ = t;
        return true;
    }
    size_t hand_out(std::span<uint8_t> buf, size_t n, int64_t t, int64_t* t_ns) {
        n = std::min(n, buf.size());
        std::memcpy(buf.data(), pending_.data(), n);
        pending_.erase(pending_.begin(), pending_.begin() + long(n));
        if (t_ns) *t_ns = t;
        return n;
    }

    std::unique_ptr<ByteStream> inner_;
    ReplayClock& c_;
    uint64_t link_ = 0;
    std::vector<uint8_t> pending_;
    int64_t real_t_ = 0;
};

std::unique_ptr<ByteStream> ReplayClock::wrap(std::unique_ptr<ByteStream> inner) {
    return std::make_unique<StampedStream>(std::move(inner), *this);
}

} // namespace fovea::sim

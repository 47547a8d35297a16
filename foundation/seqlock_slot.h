// One slot, one writer, readers that never block: the newest value of T,
// copied through relaxed atomic words so that the torn copy a reader may
// make while the writer is inside is defined behaviour (Boehm, "Can seqlocks
// get along with programming language memory models?", 2012), which a
// memcpy seqlock is not (TSan reports it). For in-process hand-offs; the
// shared-memory ring of protocol/fovea_ring.h keeps its C layout.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace fovea {

template <typename T>
class SeqlockSlot {
    static_assert(std::is_trivially_copyable_v<T>, "copied word by word");
    static constexpr size_t kWords = (sizeof(T) + 7) / 8;

public:
    // Writer only.
    void store(const T& v) {
        uint64_t w[kWords] = {};
        std::memcpy(w, &v, sizeof v);
        const uint64_t s = seq_.load(std::memory_order_relaxed);
        seq_.store(s + 1, std::memory_order_relaxed); // odd: being written
        std::atomic_thread_fence(std::memory_order_release);
        for (size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_relaxed);
        seq_.store(s + 2, std::memory_order_release);
    }
    // The value if it changed since *seen (then *seen moves on); false when
    // unchanged or while the writer is inside (try again later).
    bool load_if_new(T& out, uint64_t& seen) const {
        const uint64_t s1 = seq_.load(std::memory_order_acquire);
        if (s1 == seen || (s1 & 1)) return false;
        uint64_t w[kWords];
        for (size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_relaxed);
        std::atomic_thread_fence(std::memory_order_acquire);
        if (seq_.load(std::memory_order_relaxed) != s1) return false;
        std::memcpy(&out, w, sizeof out);
        seen = s1;
        return true;
    }

private:
    std::atomic<uint64_t> seq_{0};
    std::atomic<uint64_t> words_[kWords] = {};
};

} // namespace fovea

// A lock-free log-linear histogram of nanosecond durations (8 sub-buckets per
// octave, ~12 % resolution), for costs on the hot path: one relaxed increment
// per sample, read concurrently by the control thread.
#pragma once

#include <array>
#include <atomic>
#include <bit>
#include <cstdint>

#include <nlohmann/json.hpp>

namespace fovea {

class Histogram {
public:
    static constexpr size_t kBuckets = 16 + 40 * 8;

    void record(int64_t ns) {
        b_[index(ns < 0 ? 0 : uint64_t(ns))].fetch_add(1, std::memory_order_relaxed);
    }
    // Sparse [[upper_ns, count], ...] of the non-empty buckets.
    nlohmann::json json() const {
        nlohmann::json h = nlohmann::json::array();
        for (size_t i = 0; i < kBuckets; ++i)
            if (uint32_t n = b_[i].load(std::memory_order_relaxed)) h.push_back({upper(i), n});
        return h;
    }

    static size_t index(uint64_t v) {
        if (v < 16) return size_t(v);
        int oct = 63 - std::countl_zero(v); // >= 4
        size_t i = 16 + size_t(oct - 4) * 8 + ((v >> (oct - 3)) & 7);
        return i < kBuckets ? i : kBuckets - 1;
    }
    static uint64_t upper(size_t i) {
        if (i < 16) return i + 1;
        int oct = 4 + int((i - 16) / 8);
        uint64_t sub = (i - 16) % 8;
        return (9 + sub) << (oct - 3);
    }

private:
    std::array<std::atomic<uint32_t>, kBuckets> b_{};
};

} // namespace fovea

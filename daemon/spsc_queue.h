// A bounded single-producer single-consumer queue of fixed-size items: the
// control thread pushes device commands, the device thread pops them. No
// locks, no allocation after construction.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>

namespace fovea {

template <typename T, size_t N>
class SpscQueue {
    static_assert(N && !(N & (N - 1)), "capacity is a power of two");

public:
    SpscQueue() : items_(new T[N]) {}
    bool push(const T& v) { // producer
        size_t h = head_.load(std::memory_order_relaxed);
        if (h - tail_.load(std::memory_order_acquire) == N) return false;
        items_[h & (N - 1)] = v;
        head_.store(h + 1, std::memory_order_release);
        return true;
    }
    bool pop(T& out) { // consumer
        size_t t = tail_.load(std::memory_order_relaxed);
        if (t == head_.load(std::memory_order_acquire)) return false;
        out = items_[t & (N - 1)];
        tail_.store(t + 1, std::memory_order_release);
        return true;
    }
    size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }

private:
    std::unique_ptr<T[]> items_;
    alignas(64) std::atomic<size_t> head_{0};
    alignas(64) std::atomic<size_t> tail_{0};
};

} // namespace fovea

// CLOCK_MONOTONIC helpers: every timestamp in Fovea is int64 ns on it.
#pragma once

#include <time.h>

#include <cstdint>

#include "mono_clock.h"

namespace fovea {

// CLOCK_REALTIME - CLOCK_MONOTONIC, read as a tight pair.
inline int64_t realtime_offset_ns() {
    timespec a, r, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    clock_gettime(CLOCK_REALTIME, &r);
    clock_gettime(CLOCK_MONOTONIC, &b);
    int64_t mono = (int64_t(a.tv_sec) * 1'000'000'000 + a.tv_nsec +
                    int64_t(b.tv_sec) * 1'000'000'000 + b.tv_nsec) / 2;
    return int64_t(r.tv_sec) * 1'000'000'000 + r.tv_nsec - mono;
}

} // namespace fovea

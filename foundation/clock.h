// CLOCK_MONOTONIC helpers: every timestamp in Fovea is int64 ns on it. The
// clock itself is protocol/fovea_os.h's (the C client uses it too).
#pragma once

#include <time.h>

#include <cerrno>
#include <cstdint>

#include "fovea_os.h"

namespace fovea {

inline int64_t mono_ns() { return fovea_mono_ns(); }

inline void sleep_until_ns(int64_t t) { fovea_sleep_until_ns(t); }

inline void sleep_for_ns(int64_t d) { sleep_until_ns(mono_ns() + d); }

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

// CLOCK_MONOTONIC helpers shared by adaptors, transports and emulators.
#pragma once

#include <time.h>

#include <cerrno>
#include <cstdint>

namespace fovea {

inline int64_t mono_ns() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

inline void sleep_until_ns(int64_t t) {
    timespec ts{time_t(t / 1000000000), long(t % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
}

inline void sleep_for_ns(int64_t d) { sleep_until_ns(mono_ns() + d); }

} // namespace fovea

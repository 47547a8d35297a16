// CLOCK_MONOTONIC helpers shared by adaptors, transports and emulators.
#pragma once

#include <time.h>

#include <cerrno>
#include <cstdint>

#include "fovea_os.h"

namespace fovea {

inline int64_t mono_ns() { return fovea_mono_ns(); }

inline void sleep_until_ns(int64_t t) {
    timespec ts{time_t(t / 1000000000), long(t % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
}

inline void sleep_for_ns(int64_t d) { sleep_until_ns(mono_ns() + d); }

} // namespace fovea

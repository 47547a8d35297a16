// Process-shared futex wake/wait on a 32-bit word in the shm segment.
#pragma once

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdint>

namespace fovea {

inline void futex_wake(uint32_t* word, int count) {
    syscall(SYS_futex, word, FUTEX_WAKE, count, nullptr, nullptr, 0);
}

inline void futex_wake_all(uint32_t* word) { futex_wake(word, INT32_MAX); }

// The publish path wakes at most this many readers; each woken reader wakes
// as many more (protocol.md, "Waiting"), so the writer's cost stays constant
// and N readers wake in O(log N) hops.
inline constexpr int kWakeFanout = 2;

// Sleeps while *word == expected, up to timeout (nullptr = forever).
inline void futex_wait(const uint32_t* word, uint32_t expected, const timespec* timeout) {
    syscall(SYS_futex, word, FUTEX_WAIT, expected, timeout, nullptr, 0);
}

} // namespace fovea

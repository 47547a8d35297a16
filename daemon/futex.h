// Process-shared futex wake/wait on a 32-bit word in the shm segment.
#pragma once

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdint>

namespace fovea {

inline void futex_wake_all(uint32_t* word) {
    syscall(SYS_futex, word, FUTEX_WAKE, INT32_MAX, nullptr, nullptr, 0);
}

// Sleeps while *word == expected, up to timeout (nullptr = forever).
inline void futex_wait(const uint32_t* word, uint32_t expected, const timespec* timeout) {
    syscall(SYS_futex, word, FUTEX_WAIT, expected, timeout, nullptr, 0);
}

} // namespace fovea

// Process-shared futex wake/wait on a 32-bit word in the shm segment (the
// syscalls are protocol/fovea_os.h's, shared with the C client).
#pragma once

#include <climits>
#include <cstdint>

#include "fovea_os.h"

namespace fovea {

// Returns how many sleepers woke.
inline int futex_wake(uint32_t* word, int count) { return fovea_futex_wake(word, count); }
inline void futex_wake_all(uint32_t* word) { fovea_futex_wake(word, INT_MAX); }

// The publish path wakes at most this many readers; each woken reader wakes
// as many more (protocol.md, "Waiting"), so the writer's cost stays constant
// and N readers wake in O(log N) hops.
inline constexpr int kWakeFanout = 2;

} // namespace fovea

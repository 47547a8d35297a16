// Counts the heap allocations of the calling thread, for tests that guard the
// rule "no allocation per sample" (docs/architecture.md, "Hot path rules").
// Link fovea_alloc_count into the test binary: it interposes malloc, calloc,
// realloc and the aligned allocators (operator new reaches malloc), or, under
// ASan/TSan, which own malloc, installs the sanitizer's allocation hook.
#pragma once

#include <cstdint>

namespace fovea::test {

// Allocations made by the calling thread so far.
uint64_t thread_allocations();

// Makes one real allocation and frees it: a test checks with it that the
// counter sees allocations at all before it trusts a zero.
void allocate_once();

} // namespace fovea::test

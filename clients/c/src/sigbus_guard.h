// A truncated segment must not kill its reader. A page of a shared mapping
// past the end of its (shrunk) file raises SIGBUS on access; a guarded
// mapping instead gets anonymous zero pages mapped over it by the handler
// (the approach of libwayland's wl_shm), the access completes reading zeros
// (lock words 0: "not yet"), and the client sees tripped() and drops it.
#pragma once

#include <cstddef>

namespace fovea::client {

// Guards [base, base + size); returns a slot for the calls below, or -1 when
// every slot is taken (the mapping then stays unguarded).
int guard_mapping(const void* base, size_t size);
// Before munmap: the handler must not map over an address that is reused.
void unguard_mapping(int slot);
// True once a SIGBUS hit the guarded mapping (it now reads as zeros).
bool guard_tripped(int slot);

} // namespace fovea::client

// The segment's layout, copied out of shared memory once and validated as a
// copy: a writer that changes the header or a descriptor after the check
// cannot change what the client uses (no double fetch).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fovea_protocol.h"

namespace fovea::client {

struct Layout {
    fovea_shm_header head{};                // header as read at attach (inline descriptors included)
    std::vector<fovea_stream_desc> streams; // every stream's descriptor, validated copies
    std::vector<uint64_t> offsets;          // where each descriptor lies in the mapping (its atomics)
};

// Copies the header and every descriptor of the mapping at base (size bytes)
// and validates the copies: magic, version, sizes, stream table, and each
// ring inside the mapping (record_size >= a record header, slot_count a
// power of two, slot_size holds the record). FOVEA_OK or FOVEA_ERR_PROTOCOL.
int read_layout(const void* base, size_t size, Layout& out);

} // namespace fovea::client

// Reading the segment's layout once: the segment is untrusted input, and one
// written by a hostile process may change while we read it.
#include "layout.h"

#include <cstring>

#include "error.h"
#include "fovea/fovea.h"

namespace fovea::client {

namespace {

// memcpy out of shared memory, then a compiler barrier: later uses read the
// copy, never the segment again (the compiler may not re-load the source).
void copy_once(void* dst, const void* src, size_t n) {
    std::memcpy(dst, src, n);
    __asm__ __volatile__("" ::: "memory");
}

bool pow2(uint32_t n) { return n && !(n & (n - 1)); }

// One descriptor: its ring must lie inside the mapping; its record must at
// least hold a record header. An unknown type is fine (readers skip it).
bool desc_ok(const fovea_stream_desc& d, uint32_t id, size_t size) {
    return d.stream_id == id && d.record_size >= sizeof(fovea_record_header) && pow2(d.slot_count) &&
           uint64_t(d.slot_size) >= uint64_t(d.record_size) + sizeof(fovea_slot_header) && d.slot_size % 8 == 0 &&
           d.ring_offset % 8 == 0 && d.ring_offset <= size &&
           uint64_t(d.slot_size) * d.slot_count <= size - d.ring_offset;
}

int check_basics(const fovea_shm_header& h, size_t size) {
    if (h.version != FOVEA_PROTOCOL_VERSION)
        return fail(FOVEA_ERR_PROTOCOL, "daemon speaks protocol {}, this library {}", h.version, FOVEA_PROTOCOL_VERSION);
    // Headers may grow: a longer one is read up to what this library knows.
    if (h.header_size < sizeof(fovea_shm_header) || h.header_size % 8 || h.header_size > size ||
        h.segment_size != size || h.stream_count > FOVEA_MAX_STREAMS)
        return fail(FOVEA_ERR_PROTOCOL, "shared memory header is inconsistent (header {} bytes, size {} vs {}, {} "
                    "inline streams)", h.header_size, h.segment_size, size, h.stream_count);
    return FOVEA_OK;
}

} // namespace

int read_layout(const void* base, size_t size, Layout& out) {
    if (!base) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (size < sizeof(fovea_shm_header))
        return fail(FOVEA_ERR_PROTOCOL, "segment of {} bytes is smaller than its header", size);
    const auto* bytes = static_cast<const uint8_t*>(base);
    // magic is written last at creation: read it (acquire) before the rest.
    if (__atomic_load_n(reinterpret_cast<const uint64_t*>(bytes), __ATOMIC_ACQUIRE) != FOVEA_SHM_MAGIC)
        return fail(FOVEA_ERR_PROTOCOL, "shared memory has no Fovea magic (daemon still starting?)");
    fovea_shm_header& h = out.head;
    copy_once(&h, bytes, sizeof h);
    if (int r = check_basics(h, size); r != FOVEA_OK) return r;
    const uint32_t total = fovea_shm_stream_total(&h);
    if (total < h.stream_count) return fail(FOVEA_ERR_PROTOCOL, "stream_total {} < stream_count {}", total, h.stream_count);
    const uint64_t n = total - h.stream_count;
    if (n && (h.stream_desc_size < sizeof(fovea_stream_desc) || h.stream_desc_size % 8 ||
              h.stream_table_offset < h.header_size || h.stream_table_offset % 8 || h.stream_table_offset > size ||
              n > (size - h.stream_table_offset) / h.stream_desc_size))
        return fail(FOVEA_ERR_PROTOCOL, "stream table of {} entries of {} bytes at {} does not fit {} bytes", n,
                    h.stream_desc_size, h.stream_table_offset, size);
    out.streams.resize(total); // bounded: every entry was shown to fit the mapping
    out.offsets.resize(total);
    for (uint32_t i = 0; i < total; ++i) {
        // Offsets from the copy, never from the segment.
        const uint64_t off = i < h.stream_count
                                 ? offsetof(fovea_shm_header, streams) + uint64_t(i) * sizeof(fovea_stream_desc)
                                 : h.stream_table_offset + uint64_t(i - h.stream_count) * h.stream_desc_size;
        out.offsets[i] = off;
        if (i < h.stream_count) out.streams[i] = h.streams[i];
        else copy_once(&out.streams[i], bytes + off, sizeof(fovea_stream_desc));
        const fovea_stream_desc& d = out.streams[i];
        if (!desc_ok(d, i, size))
            return fail(FOVEA_ERR_PROTOCOL, "stream {} descriptor is inconsistent (type {}, record {}, slot {} x {} at "
                        "{}, segment {})", i, d.record_type, d.record_size, d.slot_size, d.slot_count, d.ring_offset,
                        size);
    }
    return FOVEA_OK;
}

} // namespace fovea::client

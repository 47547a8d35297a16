// Validation of untrusted protocol bytes: datagrams and segment headers.
#include <cstring>

#include "error.h"
#include "fovea/fovea.h"

using fovea::client::fail;

extern "C" {

int fovea_decode_datagram(const void* buf, size_t len, fovea_dgram_header* hdr, const void** body,
                          size_t* body_len) {
    if (!buf || !hdr || !body || !body_len) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (len < sizeof *hdr) return fail(FOVEA_ERR_PROTOCOL, "datagram of {} bytes is shorter than a header", len);
    if (len > FOVEA_DGRAM_MAX) return fail(FOVEA_ERR_PROTOCOL, "datagram of {} bytes exceeds {}", len, FOVEA_DGRAM_MAX);
    std::memcpy(hdr, buf, sizeof *hdr);
    if (hdr->magic != FOVEA_DGRAM_MAGIC) return fail(FOVEA_ERR_PROTOCOL, "bad datagram magic {:#x}", hdr->magic);
    if (hdr->version != FOVEA_PROTOCOL_VERSION)
        return fail(FOVEA_ERR_PROTOCOL, "datagram protocol {}, expected {}", hdr->version, FOVEA_PROTOCOL_VERSION);
    *body = static_cast<const uint8_t*>(buf) + sizeof *hdr;
    *body_len = len - sizeof *hdr;
    switch (hdr->kind) {
    case FOVEA_DGRAM_DATA: {
        uint32_t want = fovea_record_size(fovea_stream_record_type(hdr->stream_id));
        if (!want || hdr->record_size != want)
            return fail(FOVEA_ERR_PROTOCOL, "data for stream {} with record size {} (expected {})", hdr->stream_id,
                        hdr->record_size, want);
        if (hdr->count == 0 || size_t(hdr->count) * hdr->record_size != *body_len)
            return fail(FOVEA_ERR_PROTOCOL, "{} body bytes do not hold {} records of {}", *body_len, hdr->count,
                        hdr->record_size);
        return FOVEA_OK;
    }
    case FOVEA_DGRAM_SUBSCRIBE:
        if (*body_len != sizeof(fovea_subscribe_body))
            return fail(FOVEA_ERR_PROTOCOL, "subscribe body of {} bytes (expected {})", *body_len,
                        sizeof(fovea_subscribe_body));
        return FOVEA_OK;
    case FOVEA_DGRAM_UNSUBSCRIBE: return FOVEA_OK;
    case FOVEA_DGRAM_ACK:
    case FOVEA_DGRAM_ERROR:
        if (*body_len != sizeof(fovea_ack_body))
            return fail(FOVEA_ERR_PROTOCOL, "ack body of {} bytes (expected {})", *body_len, sizeof(fovea_ack_body));
        return FOVEA_OK;
    default: return fail(FOVEA_ERR_PROTOCOL, "unknown datagram kind {}", hdr->kind);
    }
}

// The segment is untrusted input too: every descriptor must fit the mapping.
int fovea_check_header(const fovea_shm_header* h, size_t size) {
    if (!h) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (size < sizeof *h) return fail(FOVEA_ERR_PROTOCOL, "segment of {} bytes is smaller than its header", size);
    if (__atomic_load_n(&h->magic, __ATOMIC_ACQUIRE) != FOVEA_SHM_MAGIC)
        return fail(FOVEA_ERR_PROTOCOL, "shared memory has no Fovea magic (daemon still starting?)");
    if (h->version != FOVEA_PROTOCOL_VERSION)
        return fail(FOVEA_ERR_PROTOCOL, "daemon speaks protocol {}, this library {}", h->version,
                    FOVEA_PROTOCOL_VERSION);
    if (h->header_size != sizeof(fovea_shm_header) || h->segment_size != size || h->stream_count > FOVEA_MAX_STREAMS)
        return fail(FOVEA_ERR_PROTOCOL, "shared memory header is inconsistent (size {} vs {})", h->segment_size, size);
    for (uint32_t i = 0; i < h->stream_count; ++i) {
        const fovea_stream_desc& d = h->streams[i];
        bool pow2 = d.slot_count && !(d.slot_count & (d.slot_count - 1));
        if (d.stream_id != i || d.record_size == 0 || d.record_size != fovea_record_size(d.record_type) || !pow2 ||
            d.slot_size < d.record_size + sizeof(fovea_slot_header) || d.slot_size % 8 || d.ring_offset % 8 ||
            d.ring_offset > size || uint64_t(d.slot_size) * d.slot_count > size - d.ring_offset)
            return fail(FOVEA_ERR_PROTOCOL, "stream {} descriptor is inconsistent", i);
    }
    return FOVEA_OK;
}

} // extern "C"

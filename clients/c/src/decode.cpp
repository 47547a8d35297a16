// Validation of untrusted protocol bytes: datagrams and segment headers, by
// the evolution rules of docs/protocol.md §8 (any minor of major 1 is read).
#include <cstring>

#include "error.h"
#include "fovea/fovea.h"
#include "layout.h"

using fovea::client::fail;

namespace {

// DATA: the record type is the classic stream's in 1.0, and is carried in
// fovea_dgram_ext from 1.1 on (any stream id).
int check_data(const fovea_dgram_header* hdr, const uint8_t* buf, size_t hsize, size_t body_len) {
    uint32_t type = 0;
    if (hdr->minor == 0) {
        type = fovea_stream_record_type(hdr->stream_id);
        if (!type) return fail(FOVEA_ERR_PROTOCOL, "1.0 data for stream {}, which 1.0 does not have", hdr->stream_id);
    } else {
        if (hsize < FOVEA_DGRAM_HEADER_1_1)
            return fail(FOVEA_ERR_PROTOCOL, "1.{} data datagram with a {}-byte header (needs {})", hdr->minor, hsize,
                        FOVEA_DGRAM_HEADER_1_1);
        fovea_dgram_ext ext;
        std::memcpy(&ext, buf + sizeof *hdr, sizeof ext);
        type = ext.record_type;
    }
    const uint32_t want = fovea_record_size(type);
    // 1.0 records have exactly their size; a later minor's may be longer.
    if (hdr->record_size < sizeof(fovea_record_header) || (want && hdr->record_size < want) ||
        (hdr->minor == 0 && hdr->record_size != want))
        return fail(FOVEA_ERR_PROTOCOL, "data for stream {} with record size {} (type {} needs {})", hdr->stream_id,
                    hdr->record_size, type, want ? want : uint32_t(sizeof(fovea_record_header)));
    if (hdr->count == 0 || size_t(hdr->count) * hdr->record_size != body_len)
        return fail(FOVEA_ERR_PROTOCOL, "{} body bytes do not hold {} records of {}", body_len, hdr->count,
                    hdr->record_size);
    return FOVEA_OK;
}

// Exact in 1.0; at least as long from 1.1 on (later minors may append).
int check_body(const fovea_dgram_header* hdr, size_t body_len, size_t want, const char* what) {
    if (hdr->minor == 0 ? body_len != want : body_len < want)
        return fail(FOVEA_ERR_PROTOCOL, "{} body of {} bytes (expected {})", what, body_len, want);
    return FOVEA_OK;
}

int check_subscribe(const fovea_dgram_header* hdr, const uint8_t* body, size_t body_len) {
    const size_t base = sizeof(fovea_subscribe_body);
    if (hdr->minor == 0) return check_body(hdr, body_len, base, "subscribe");
    if (body_len < base + sizeof(fovea_subscribe_ext))
        return fail(FOVEA_ERR_PROTOCOL, "1.{} subscribe body of {} bytes (needs {})", hdr->minor, body_len,
                    base + sizeof(fovea_subscribe_ext));
    fovea_subscribe_ext ext;
    std::memcpy(&ext, body + base, sizeof ext);
    if (ext.id_count > (body_len - base - sizeof ext) / 4)
        return fail(FOVEA_ERR_PROTOCOL, "subscribe lists {} stream ids in {} bytes", ext.id_count, body_len);
    return FOVEA_OK;
}

// STREAMS_REQUEST / REPLY: a reply's entries, entry_size apart, must lie
// inside the datagram and be at least as long as this minor's.
int check_streams(const fovea_dgram_header* hdr, const uint8_t* body, size_t body_len) {
    if (body_len < sizeof(fovea_streams_body))
        return fail(FOVEA_ERR_PROTOCOL, "streams body of {} bytes (needs {})", body_len, sizeof(fovea_streams_body));
    if (hdr->kind == FOVEA_DGRAM_STREAMS_REQUEST) return FOVEA_OK;
    fovea_streams_body b;
    std::memcpy(&b, body, sizeof b);
    if (b.count && b.entry_size < sizeof(fovea_stream_entry))
        return fail(FOVEA_ERR_PROTOCOL, "streams reply with {}-byte entries (needs {})", b.entry_size,
                    sizeof(fovea_stream_entry));
    if (size_t(b.count) * b.entry_size > body_len - sizeof b)
        return fail(FOVEA_ERR_PROTOCOL, "streams reply of {} body bytes does not hold {} entries of {}", body_len,
                    b.count, b.entry_size);
    if (b.count > b.total || b.first > uint32_t(b.total) - b.count)
        return fail(FOVEA_ERR_PROTOCOL, "streams reply entries {}..{} outside the {} streams it counts", b.first,
                    uint64_t(b.first) + b.count, b.total);
    return FOVEA_OK;
}

} // namespace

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
    // 1.0 wrote these bytes as the zero high halves of u16 version and kind.
    if (hdr->minor == 0 && hdr->header_words != 0)
        return fail(FOVEA_ERR_PROTOCOL, "1.0 datagram with header_words {}", hdr->header_words);
    const size_t hsize = fovea_dgram_header_size(hdr);
    if (hsize < sizeof *hdr || hsize > len)
        return fail(FOVEA_ERR_PROTOCOL, "datagram header of {} bytes in a {}-byte datagram", hsize, len);
    const auto* bytes = static_cast<const uint8_t*>(buf);
    *body = bytes + hsize;
    *body_len = len - hsize;
    switch (hdr->kind) {
    case FOVEA_DGRAM_DATA: return check_data(hdr, bytes, hsize, *body_len);
    case FOVEA_DGRAM_SUBSCRIBE: return check_subscribe(hdr, bytes + hsize, *body_len);
    case FOVEA_DGRAM_UNSUBSCRIBE: return check_body(hdr, *body_len, 0, "unsubscribe");
    case FOVEA_DGRAM_ACK:
    case FOVEA_DGRAM_ERROR: return check_body(hdr, *body_len, sizeof(fovea_ack_body), "ack");
    case FOVEA_DGRAM_CHALLENGE: return check_body(hdr, *body_len, sizeof(fovea_challenge_body), "challenge");
    case FOVEA_DGRAM_SUBSCRIBE_COOKIE:
        if (*body_len < sizeof(fovea_cookie_body))
            return fail(FOVEA_ERR_PROTOCOL, "subscribe-cookie body of {} bytes (needs {})", *body_len,
                        sizeof(fovea_cookie_body));
        return check_subscribe(hdr, bytes + hsize + sizeof(fovea_cookie_body), *body_len - sizeof(fovea_cookie_body));
    case FOVEA_DGRAM_TIME_REQUEST: // the kinds 1.0 has no number for
    case FOVEA_DGRAM_TIME_REPLY:
    case FOVEA_DGRAM_STREAMS_REQUEST:
    case FOVEA_DGRAM_STREAMS_REPLY:
        if (hdr->minor == 0) return fail(FOVEA_ERR_PROTOCOL, "1.0 datagram of kind {} (a 1.1 kind)", hdr->kind);
        if (hdr->kind == FOVEA_DGRAM_TIME_REQUEST || hdr->kind == FOVEA_DGRAM_TIME_REPLY)
            return check_body(hdr, *body_len, sizeof(fovea_time_body), "time");
        return check_streams(hdr, bytes + hsize, *body_len);
    default: return fail(FOVEA_ERR_PROTOCOL, "unknown datagram kind {}", hdr->kind);
    }
}

// The segment is untrusted input too: every descriptor must fit the mapping.
// Validated as a copy (read_layout), so that the answer holds for what a
// caller then uses from that copy.
int fovea_check_header(const fovea_shm_header* h, size_t size) {
    fovea::client::Layout layout;
    return fovea::client::read_layout(h, size, layout);
}

} // extern "C"

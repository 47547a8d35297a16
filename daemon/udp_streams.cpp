#include "udp_streams.h"

#include <sys/socket.h>

#include <algorithm>
#include <cstring>

#include "segment.h"

namespace fovea {

bool answer_streams_request(int sock, const fovea_dgram_header& h, const uint8_t* body, size_t len,
                            size_t request_len, const sockaddr_in& to, const Segment& seg) {
    // Later minors may append to the body; 1.0 has no such kind.
    if (h.minor == 0 || len < sizeof(fovea_streams_body)) return false;
    fovea_streams_body req;
    std::memcpy(&req, body, sizeof req);
    const uint32_t total = seg.stream_count();
    const uint32_t first = std::min(req.first, total);
    const uint32_t count = std::min<uint32_t>(total - first, FOVEA_STREAMS_FIT(std::min<size_t>(request_len, FOVEA_DGRAM_MAX)));
    struct {
        fovea_dgram_header h;
        fovea_streams_body b;
        fovea_stream_entry e[FOVEA_STREAMS_PER_DGRAM];
    } m{};
    m.h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_STREAMS_REPLY);
    m.h.generation = seg.header().generation;
    m.b = {req.client_nonce, first, uint16_t(total), uint16_t(count), uint16_t(sizeof(fovea_stream_entry)), 0, 0};
    for (uint32_t i = 0; i < count; ++i) {
        const StreamSpec& spec = seg.spec(first + i);
        fovea_stream_entry& e = m.e[i];
        std::memcpy(e.name, spec.name.data(), std::min(spec.name.size(), sizeof e.name - 1));
        e.stream_id = first + i;
        e.record_type = spec.record_type;
        e.record_size = spec.record_size;
        e.flags = __atomic_load_n(&seg.stream(first + i).flags, __ATOMIC_ACQUIRE) & FOVEA_STREAM_ACTIVE;
    }
    sendto(sock, &m, FOVEA_STREAMS_REQUEST_LEN(count), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    return true;
}

} // namespace fovea

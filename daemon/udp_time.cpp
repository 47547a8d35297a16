#include "udp_time.h"

#include <sys/socket.h>

#include <cstring>

#include "foundation/clock.h"

namespace fovea {

bool answer_time_request(int sock, const fovea_dgram_header& h, const uint8_t* body, size_t len,
                         const sockaddr_in& to, uint64_t generation, int64_t t1_ns) {
    // Later minors may append to the body; 1.0 has no such kind.
    if (h.minor == 0 || len < sizeof(fovea_time_body)) return false;
    struct {
        fovea_dgram_header h;
        fovea_time_body b;
    } m;
    m.h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_TIME_REPLY);
    m.h.generation = generation;
    std::memcpy(&m.b, body, sizeof m.b);
    m.b.t1_daemon_ns = t1_ns;
    m.b.t2_daemon_ns = mono_ns(); // last, so the daemon's own work is excluded from the round trip
    sendto(sock, &m, sizeof m, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    return true;
}

} // namespace fovea

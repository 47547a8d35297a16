// Clock sync for UDP clients on other hosts: the daemon's half of the
// NTP-style exchange (TIME_REQUEST -> TIME_REPLY, docs/protocol.md §5.2).
// Stateless: a request needs no subscription and the reply is no larger than
// the request, so answering cannot amplify traffic.
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>

#include "fovea_protocol.h"

namespace fovea {

// Answers one TIME_REQUEST whose body (after its header) is body[0..len):
// echoes nonce and t0 with t1 (CLOCK_MONOTONIC when the request was read, from
// the caller) and t2 (stamped just before the send). False, sending nothing,
// when the request is malformed: a 1.0 header (the kind is 1.1's) or a body
// shorter than fovea_time_body.
bool answer_time_request(int sock, const fovea_dgram_header& h, const uint8_t* body, size_t len,
                         const sockaddr_in& to, uint64_t generation, int64_t t1_ns);

} // namespace fovea

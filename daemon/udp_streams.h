// The stream table over UDP (STREAMS_REQUEST -> STREAMS_REPLY, docs/protocol.md
// §5.3): how a client on another host, which has no segment to read, finds
// streams by name. Stateless, like clock sync: the reply is never longer than
// the request that asked for it, so answering cannot amplify traffic, and no
// address needs proving first.
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>

#include "fovea_protocol.h"

namespace fovea {

class Segment;

// Answers one STREAMS_REQUEST of request_len datagram bytes whose body (after
// its header) is body[0..len): the entries from the requested first id on that
// fit in request_len. False, sending nothing, when the request is malformed:
// a 1.0 header (the kind is 1.1's) or a body shorter than fovea_streams_body.
bool answer_streams_request(int sock, const fovea_dgram_header& h, const uint8_t* body, size_t len,
                            size_t request_len, const sockaddr_in& to, const Segment& seg);

} // namespace fovea

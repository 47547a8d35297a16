// The daemon's stream table over UDP (STREAMS_REQUEST/REPLY, docs/protocol.md
// §5.3): listing it, and resolving stream names to the ids of one daemon
// generation, for the subscriber and fovea_udp_streams.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fovea/fovea.h"

namespace fovea::client {

struct UdpStreamList {
    uint64_t generation = 0;
    std::vector<fovea_stream_entry> entries; // by id, 0 .. total-1
};

// Lists every stream over fd (connected to the daemon), page by page, each
// page tried three times (try_ms each); other datagrams arriving on fd (a
// subscription's data) are dropped meanwhile. Starts over, three times at
// most, when the daemon's generation changes between pages.
int udp_list_streams(int fd, const std::string& where, int try_ms, UdpStreamList& out);

// Id of each name in list, appended to ids; an unknown name is an error
// naming the streams the daemon has.
int udp_resolve_names(const UdpStreamList& list, const std::vector<std::string>& names, std::vector<uint32_t>& ids);

// Id of a classic stream name ("gaze", ... "status"), or UINT32_MAX.
uint32_t classic_stream_id(const std::string& name);

} // namespace fovea::client

// What the daemon's local sockets (control: JSON lines, command: binary
// packets) grant their connections (issue 11), in one place so both refuse
// and expire alike: a total cap; a per-uid cap, so one local user's idle
// connections cannot lock every other client out; and a stall time after
// which a connection that began something and did not finish it (a
// half-written request, an answer it does not read) is closed.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "access.h"

namespace fovea {

struct ConnectionLimits {
    size_t max_total;
    size_t max_per_uid;
    int64_t stall_ns;
};

// The slots of one socket's connections, counted per uid.
class ConnectionSlots {
public:
    // what: the socket, for the refusal ("control", "command").
    ConnectionSlots(const char* what, ConnectionLimits limits) : what_(what), limits_(limits) {}
    // Takes a slot for peer: "" if it got one, else why not, for the peer
    // ("too many command connections from uid 1000 (16 at most per uid)").
    std::string take(const Peer& peer);
    // The connection of peer closed (every take() that returned "" has one).
    void give_back(const Peer& peer);
    // A stall clock started at since_ns has run out by now_ns.
    bool stalled(int64_t since_ns, int64_t now_ns) const { return now_ns - since_ns > limits_.stall_ns; }
    const ConnectionLimits& limits() const { return limits_; }
    size_t used() const { return used_; }

private:
    const char* what_;
    ConnectionLimits limits_;
    size_t used_ = 0;
    std::unordered_map<uid_t, size_t> per_uid_;
};

} // namespace fovea

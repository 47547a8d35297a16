// The binary command socket: RUNTIME/command, a Unix SOCK_SEQPACKET socket.
// One fovea_command per packet, one fovea_command_reply back, in order (the
// path for command streams: no JSON on either side). The peer's credentials
// are read at accept; the router checks its role per command. Served on the
// main thread's event loop, like the control socket, and under the same kind
// of limits (connection_limits.h): total and per-uid caps, and a stall time.
// A packet is never half-written, so what stalls here is a client that does
// not read its replies: its next reply waits (never dropped), its further
// commands wait in the kernel until it reads, and after the stall time the
// connection is closed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>

#include "access.h"
#include "connection_limits.h"
#include "event_loop.h"
#include "fovea_command.h"

namespace fovea {

class CommandServer {
public:
    // 64 connections, 16 per uid; a reply not taken for 10 s closes the connection.
    static constexpr ConnectionLimits kLimits{64, 16, 10'000'000'000};
    using Handler = std::function<fovea_command_reply(const fovea_command&, const Peer&, uint64_t session)>;
    using CloseHandler = std::function<void(uint64_t session)>;

    // next_session: shared with the control server so session ids are unique.
    CommandServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close, uint64_t& next_session,
                  ConnectionLimits limits = kLimits);
    ~CommandServer();
    const std::string& path() const { return path_; }
    // Decodes one packet of n bytes (untrusted): fills c, or returns the
    // refusal to send back.
    static bool decode(const uint8_t* p, size_t n, fovea_command& c, fovea_command_reply& refusal);
    // Closes connections whose reply waited longer than the stall time
    // (called from the daemon's tick).
    void expire(int64_t now_ns);
    size_t sessions() const { return sessions_.size(); }

private:
    struct Session {
        uint64_t id;
        Peer peer;
        bool waiting = false;      // `reply` could not be sent yet: no command is read meanwhile
        fovea_command_reply reply{};
        int64_t waiting_since_ns = 0;
    };
    void accept_one();
    void on_packet(int fd);
    bool send_reply(int fd, Session& s, const fovea_command_reply& r); // false: the session was dropped
    void flush(int fd);
    void drop(int fd);

    EventLoop& loop_;
    std::string path_;
    int listen_fd_ = -1;
    Handler handler_;
    CloseHandler on_close_;
    uint64_t& next_session_;
    ConnectionSlots slots_;
    std::unordered_map<int, Session> sessions_;
};

} // namespace fovea

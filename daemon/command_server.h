// The binary command socket: RUNTIME/command, a Unix SOCK_SEQPACKET socket.
// One fovea_command per packet, one fovea_command_reply back, in order (the
// path for command streams: no JSON on either side). The peer's credentials
// are read at accept; the router checks its role per command. Served on the
// main thread's event loop, like the control socket.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>

#include "access.h"
#include "event_loop.h"
#include "fovea_command.h"

namespace fovea {

class CommandServer {
public:
    static constexpr size_t kMaxSessions = 64;
    using Handler = std::function<fovea_command_reply(const fovea_command&, const Peer&, uint64_t session)>;
    using CloseHandler = std::function<void(uint64_t session)>;

    // next_session: shared with the control server so session ids are unique.
    CommandServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close, uint64_t& next_session);
    ~CommandServer();
    const std::string& path() const { return path_; }
    // Decodes one packet of n bytes (untrusted): fills c, or returns the
    // refusal to send back.
    static bool decode(const uint8_t* p, size_t n, fovea_command& c, fovea_command_reply& refusal);

private:
    struct Session {
        uint64_t id;
        Peer peer;
    };
    void accept_one();
    void on_packet(int fd);
    void drop(int fd);

    EventLoop& loop_;
    std::string path_;
    int listen_fd_ = -1;
    Handler handler_;
    CloseHandler on_close_;
    uint64_t& next_session_;
    std::unordered_map<int, Session> sessions_;
};

} // namespace fovea

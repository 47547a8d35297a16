// The control socket: a Unix stream socket in the runtime folder speaking JSON
// lines, one request -> one response. Bad requests get {"ok":false,"error":..}
// and the connection (and the daemon) carry on. A client's declared stream
// needs last as long as its connection.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "event_loop.h"

namespace fovea {

struct ControlSession {
    int fd = -1;
    std::string in;         // bytes received, not yet a full line
    bool discarding = false; // inside an oversized line: drop until newline
    uint32_t subscribed = 0; // stream bits this connection declared
};

class ControlServer {
public:
    static constexpr size_t kMaxLine = 64 * 1024;
    static constexpr size_t kMaxSessions = 128;
    using Handler = std::function<nlohmann::json(const nlohmann::json& req, ControlSession& s)>;
    using CloseHandler = std::function<void(ControlSession& s)>;

    ControlServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close);
    ~ControlServer();
    const std::string& path() const { return path_; }

private:
    void accept_one();
    void on_data(int fd);
    void drop(int fd);
    void answer(ControlSession& s, std::string line);

    EventLoop& loop_;
    std::string path_;
    int listen_fd_ = -1;
    bool activated_ = false; // listen_fd_ came from systemd (socket activation)
    Handler handler_;
    CloseHandler on_close_;
    std::unordered_map<int, std::unique_ptr<ControlSession>> sessions_;
};

} // namespace fovea

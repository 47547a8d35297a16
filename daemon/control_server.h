// The control socket: a Unix stream socket in the runtime folder speaking JSON
// lines, one request -> one response. Bad requests get {"ok":false,"error":..}
// and the connection (and the daemon) carry on. A client's declared stream
// needs last as long as its connection.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "access.h"
#include "connection_limits.h"
#include "event_loop.h"

namespace fovea {

struct ControlSession {
    int fd = -1;
    uint64_t id = 0;        // unique across the control and command sockets
    Peer peer;              // SO_PEERCRED at accept
    std::string in;         // bytes received, not yet a full line
    bool discarding = false; // inside an oversized line: drop until newline
    std::string out;        // answer bytes the socket did not take yet (sent on EPOLLOUT, in order)
    std::string held;       // bytes received but not parsed: reading pauses while `out` is backed up
    bool paused = false;    // not reading (kPauseReading): requests wait in the kernel's buffer
    bool eof = false;       // the peer shut its side: dropped once `out` is sent
    int64_t in_since_ns = 0;  // when the unfinished request in `in` began
    int64_t out_since_ns = 0; // when `out` last became non-empty
    std::set<uint32_t> subscribed; // streams this connection declared
};

class ControlServer {
public:
    static constexpr size_t kMaxLine = 64 * 1024;
    // 128 connections, 32 per uid (idle connections are legitimate:
    // subscriptions last as long as their connection); a request begun but
    // not finished, or an answer not taken, for 10 s: the connection is
    // closed (a half-written request holds a slot).
    static constexpr ConnectionLimits kLimits{128, 32, 10'000'000'000};
    // Unsent answers beyond this stop the reading of that connection's
    // requests until the client takes them (each connection then holds at
    // most this plus one answer and one read), so pipelining without reading
    // cannot make the daemon hold answers for it without bound.
    static constexpr size_t kPauseReading = 256u << 10;
    // Unsent answers beyond this (one giant answer): the client is dropped.
    static constexpr size_t kMaxPending = 16u << 20;
    // Bytes read from one connection per wake: a flood cannot hold the loop.
    static constexpr size_t kReadBudget = 64u << 10;
    using Handler = std::function<nlohmann::json(const nlohmann::json& req, ControlSession& s)>;
    using CloseHandler = std::function<void(ControlSession& s)>;

    // next_session: shared with the command server so session ids are unique.
    ControlServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close, uint64_t& next_session,
                  ConnectionLimits limits = kLimits);
    ~ControlServer();
    const std::string& path() const { return path_; }
    // Visits every open session (a reload that replaces the segment drops
    // their subscriptions).
    void for_each_session(const std::function<void(ControlSession&)>& f) {
        for (auto& [fd, s] : sessions_) f(*s);
    }
    // Closes connections stalled for the limits' stall time (called from the daemon's tick).
    void expire(int64_t now_ns);
    size_t sessions() const { return sessions_.size(); }

private:
    void accept_one();
    void on_data(int fd);
    // Parses and answers data; pauses (keeping the rest in s.held) when the
    // answers back up. False if the session was dropped.
    bool consume(ControlSession& s, const char* data, size_t n);
    void watch(ControlSession& s); // epoll interest from paused / eof / out
    void drop(int fd);
    void answer(ControlSession& s, std::string line);
    void queue(ControlSession& s, const std::string& line); // may drop the session
    void flush(int fd);
    bool refuse(int fd, const Peer& peer);

    EventLoop& loop_;
    std::string path_;
    int listen_fd_ = -1;
    bool activated_ = false; // listen_fd_ came from systemd (socket activation)
    Handler handler_;
    CloseHandler on_close_;
    uint64_t& next_session_;
    ConnectionSlots slots_;
    std::unordered_map<int, std::unique_ptr<ControlSession>> sessions_;
};

} // namespace fovea

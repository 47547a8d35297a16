#include "control_server.h"

#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "foundation/clock.h"
#include "log.h"
#include "systemd_notify.h"
#include "unix_listener.h"

namespace fovea {

namespace {

nlohmann::json error_reply(std::string msg) { return {{"ok", false}, {"error", std::move(msg)}}; }

// One answer line, "ok" first: minimal clients test the prefix {"ok":true or
// {"ok":false (docs/protocol.md §6), refusals included.
std::string reply_line(const nlohmann::json& reply) {
    nlohmann::ordered_json out;
    out["ok"] = reply.is_object() && reply.value("ok", false);
    if (reply.is_object())
        for (auto& [k, v] : reply.items())
            if (k != "ok") out[k] = v;
    return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

constexpr uint32_t kReadEvents = EPOLLIN | EPOLLRDHUP;

} // namespace

ControlServer::ControlServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close,
                             uint64_t& next_session, ConnectionLimits limits)
    : loop_(loop), path_(std::move(path)), handler_(std::move(h)), on_close_(std::move(on_close)),
      next_session_(next_session), slots_("control", limits) {
    listen_fd_ = take_activated_socket(path_); // fovead.socket bound it before we started
    if (listen_fd_ >= 0) {
        activated_ = true;
        loop_.add(listen_fd_, EPOLLIN, [this](uint32_t) { accept_one(); });
        return;
    }
    listen_fd_ = listen_unix(path_, SOCK_STREAM, "control socket");
    loop_.add(listen_fd_, EPOLLIN, [this](uint32_t) { accept_one(); });
}

ControlServer::~ControlServer() {
    while (!sessions_.empty()) drop(sessions_.begin()->first);
    loop_.remove(listen_fd_);
    close(listen_fd_);
    if (!activated_) unlink(path_.c_str()); // an activated socket belongs to its .socket unit
}

// Takes a slot for a new connection, or refuses it over the total or the
// per-uid cap with the reason. The socket is new and its buffer empty: the
// short line always fits.
bool ControlServer::refuse(int fd, const Peer& peer) {
    const std::string why = slots_.take(peer);
    if (why.empty()) return false;
    const std::string line = reply_line(error_reply(why));
    (void)!send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    return true;
}

void ControlServer::accept_one() {
    int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    Peer peer = read_peer(fd);
    if (refuse(fd, peer)) {
        close(fd);
        return;
    }
    auto s = std::make_unique<ControlSession>();
    s->fd = fd;
    s->id = ++next_session_;
    s->peer = std::move(peer);
    sessions_[fd] = std::move(s);
    loop_.add(fd, kReadEvents, [this, fd](uint32_t ev) {
        if (ev & EPOLLOUT) flush(fd);
        auto it = sessions_.find(fd);
        if (it == sessions_.end() || !(ev & ~uint32_t(EPOLLOUT))) return;
        if (it->second->paused || it->second->eof) flush(fd); // a hang-up while not reading: send fails, drops
        else on_data(fd);
    });
}

void ControlServer::expire(int64_t now) {
    std::vector<int> stalled;
    for (const auto& [fd, s] : sessions_) {
        const bool half_request = // not while paused: then the daemon is the one not reading
            !s->paused && (!s->in.empty() || s->discarding) && slots_.stalled(s->in_since_ns, now);
        const bool unread = !s->out.empty() && slots_.stalled(s->out_since_ns, now);
        if (half_request || unread) stalled.push_back(fd);
    }
    for (int fd : stalled) {
        const ControlSession& s = *sessions_[fd];
        log_warn("control connection of {} closed: {} for {} s", s.peer.describe(),
                 s.out.empty() ? "request left unfinished" : "answers not read",
                 double(slots_.limits().stall_ns) / 1e9);
        drop(fd);
    }
}

// Answers go out whole and in order: what the socket does not take now waits
// in s.out for EPOLLOUT (never dropped, never spliced into another line).
void ControlServer::queue(ControlSession& s, const std::string& line) {
    size_t off = 0;
    while (s.out.empty() && off < line.size()) {
        ssize_t n = send(s.fd, line.data() + off, line.size() - off, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
        if (n <= 0) return; // peer gone: EPOLLRDHUP/recv() drops the session
        off += size_t(n);
    }
    if (off == line.size()) return;
    const bool was_empty = s.out.empty();
    s.out.append(line, off, std::string::npos);
    if (was_empty) {
        s.out_since_ns = mono_ns();
        watch(s);
    }
    if (s.out.size() > kMaxPending) {
        log_warn("control connection of {} closed: {} bytes of answers not read", s.peer.describe(), s.out.size());
        drop(s.fd);
    }
}

void ControlServer::flush(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    ControlSession& s = *it->second;
    size_t off = 0;
    while (off < s.out.size()) {
        ssize_t n = send(fd, s.out.data() + off, s.out.size() - off, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
        if (n <= 0) {
            drop(fd);
            return;
        }
        off += size_t(n);
    }
    s.out.erase(0, off);
    if (off) s.out_since_ns = mono_ns(); // progress: the stall clock restarts
    if (s.out.empty() && s.eof) {
        drop(fd);
        return;
    }
    if (s.paused && s.out.size() <= kPauseReading / 2) { // taken: the held requests are answered now
        s.paused = false;
        s.in_since_ns = mono_ns(); // the unfinished request's clock runs from now
        std::string held;
        held.swap(s.held);
        if (!consume(s, held.data(), held.size())) return;
    }
    watch(s);
}

void ControlServer::drop(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    on_close_(*it->second);
    slots_.give_back(it->second->peer);
    loop_.remove(fd);
    close(fd);
    sessions_.erase(it);
}

void ControlServer::on_data(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    ControlSession& s = *it->second;
    char buf[8192];
    for (size_t budget = kReadBudget; budget >= sizeof buf && !s.paused;) {
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
        if (n < 0 || (n == 0 && s.out.empty())) {
            drop(fd);
            return;
        }
        if (n == 0) { // shut for writing, still reading: the answers owed go out first
            s.eof = true;
            watch(s);
            return;
        }
        budget -= size_t(n);
        if (!consume(s, buf, size_t(n))) return;
    }
}

bool ControlServer::consume(ControlSession& s, const char* data, size_t n) {
    const int fd = s.fd;
    for (size_t i = 0; i < n; ++i) {
        const char c = data[i];
        if (c == '\n') {
            if (s.discarding) {
                s.discarding = false;
                queue(s, reply_line(error_reply(fmt::format("request longer than {} bytes", kMaxLine))));
            } else {
                std::string line;
                line.swap(s.in);
                answer(s, line);
            }
            if (sessions_.find(fd) == sessions_.end()) return false;
            if (s.out.size() > kPauseReading) {
                s.held.assign(data + i + 1, n - i - 1);
                s.paused = true;
                watch(s);
                return true;
            }
        } else if (!s.discarding) {
            if (s.in.empty()) s.in_since_ns = mono_ns();
            s.in.push_back(c);
            if (s.in.size() > kMaxLine) {
                s.in.clear();
                s.in.shrink_to_fit();
                s.discarding = true;
            }
        }
    }
    return true;
}

void ControlServer::watch(ControlSession& s) {
    uint32_t ev = s.paused || s.eof ? 0 : kReadEvents;
    if (!s.out.empty()) ev |= EPOLLOUT;
    loop_.modify(s.fd, ev);
}

void ControlServer::answer(ControlSession& s, std::string line) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) return; // blank line: ignore
    nlohmann::json reply;
    nlohmann::json req = nlohmann::json::parse(line, nullptr, false);
    if (req.is_discarded()) {
        reply = error_reply("request is not valid JSON");
    } else if (!req.is_object() || !req.contains("cmd") || !req["cmd"].is_string()) {
        reply = error_reply("request must be a JSON object with a string \"cmd\"");
    } else {
        try {
            reply = handler_(req, s);
        } catch (const std::exception& e) {
            reply = error_reply(e.what());
        }
    }
    queue(s, reply_line(reply));
}

} // namespace fovea

#include "control_server.h"

#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "log.h"
#include "systemd_notify.h"
#include "unix_listener.h"

namespace fovea {

namespace {
nlohmann::json error_reply(std::string msg) { return {{"ok", false}, {"error", std::move(msg)}}; }

void send_all(int fd, const std::string& s) {
    size_t off = 0;
    while (off < s.size()) {
        ssize_t n = send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return; // peer gone or not reading: it loses its answer, nobody else does
        off += size_t(n);
    }
}
} // namespace

ControlServer::ControlServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close,
                             uint64_t& next_session)
    : loop_(loop), path_(std::move(path)), handler_(std::move(h)), on_close_(std::move(on_close)),
      next_session_(next_session) {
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

void ControlServer::accept_one() {
    int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    if (sessions_.size() >= kMaxSessions) {
        send_all(fd, error_reply("too many control connections").dump() + "\n");
        close(fd);
        return;
    }
    auto s = std::make_unique<ControlSession>();
    s->fd = fd;
    s->id = ++next_session_;
    s->peer = read_peer(fd);
    sessions_[fd] = std::move(s);
    loop_.add(fd, EPOLLIN | EPOLLRDHUP, [this, fd](uint32_t) { on_data(fd); });
}

void ControlServer::drop(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    on_close_(*it->second);
    loop_.remove(fd);
    close(fd);
    sessions_.erase(it);
}

void ControlServer::on_data(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    ControlSession& s = *it->second;
    char buf[8192];
    for (;;) {
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
        if (n <= 0) {
            drop(fd);
            return;
        }
        for (ssize_t i = 0; i < n; ++i) {
            char c = buf[i];
            if (c == '\n') {
                if (s.discarding) {
                    s.discarding = false;
                    send_all(fd, error_reply(fmt::format("request longer than {} bytes", kMaxLine)).dump() + "\n");
                } else {
                    std::string line;
                    line.swap(s.in);
                    answer(s, line);
                    if (sessions_.find(fd) == sessions_.end()) return;
                }
            } else if (!s.discarding) {
                s.in.push_back(c);
                if (s.in.size() > kMaxLine) {
                    s.in.clear();
                    s.in.shrink_to_fit();
                    s.discarding = true;
                }
            }
        }
    }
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
    // "ok" goes first: minimal clients may test the prefix {"ok":true.
    nlohmann::ordered_json out;
    out["ok"] = reply.is_object() && reply.value("ok", false);
    if (reply.is_object())
        for (auto& [k, v] : reply.items())
            if (k != "ok") out[k] = v;
    send_all(s.fd, out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

} // namespace fovea

#include "command_server.h"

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
#include "unix_listener.h"

namespace fovea {

namespace {
fovea_command_reply malformed(uint64_t client_seq, const std::string& why) {
    fovea_command_reply r{};
    r.magic = FOVEA_CMD_MAGIC;
    r.version = FOVEA_CMD_VERSION;
    r.size = sizeof r;
    r.status = FOVEA_CMD_REFUSED;
    r.error = FOVEA_CMD_EMALFORMED;
    r.client_seq = client_seq;
    std::snprintf(r.reason, sizeof r.reason, "%s", why.c_str());
    return r;
}
constexpr size_t kHeaderBytes = offsetof(fovea_command, device); // magic .. client_seq
} // namespace

CommandServer::CommandServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close,
                             uint64_t& next_session)
    : loop_(loop), path_(std::move(path)), handler_(std::move(h)), on_close_(std::move(on_close)),
      next_session_(next_session) {
    listen_fd_ = listen_unix(path_, SOCK_SEQPACKET, "command socket");
    loop_.add(listen_fd_, EPOLLIN, [this](uint32_t) { accept_one(); });
}

CommandServer::~CommandServer() {
    while (!sessions_.empty()) drop(sessions_.begin()->first);
    loop_.remove(listen_fd_);
    close(listen_fd_);
    unlink(path_.c_str());
}

void CommandServer::accept_one() {
    int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    if (sessions_.size() >= kMaxSessions) {
        fovea_command_reply r = malformed(0, "too many command connections");
        r.error = FOVEA_CMD_EQUEUE;
        (void)!send(fd, &r, sizeof r, MSG_NOSIGNAL);
        close(fd);
        return;
    }
    sessions_[fd] = Session{++next_session_, read_peer(fd)};
    loop_.add(fd, EPOLLIN | EPOLLRDHUP, [this, fd](uint32_t) { on_packet(fd); });
}

void CommandServer::drop(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    uint64_t id = it->second.id;
    loop_.remove(fd);
    close(fd);
    sessions_.erase(it);
    on_close_(id);
}

bool CommandServer::decode(const uint8_t* p, size_t n, fovea_command& c, fovea_command_reply& refusal) {
    c = fovea_command{};
    if (n < kHeaderBytes) {
        refusal = malformed(0, fmt::format("command of {} bytes is shorter than its {}-byte header", n, kHeaderBytes));
        return false;
    }
    // A longer command from a newer client: the known prefix counts.
    std::memcpy(&c, p, std::min(n, sizeof c));
    if (c.magic != FOVEA_CMD_MAGIC) {
        refusal = malformed(c.client_seq, fmt::format("bad command magic {:#x}", c.magic));
        return false;
    }
    if (c.version != FOVEA_CMD_VERSION) {
        refusal = malformed(c.client_seq, fmt::format("command version {}; this daemon speaks {}", c.version,
                                                      FOVEA_CMD_VERSION));
        return false;
    }
    if (c.axis_count > FOVEA_CMD_MAX_AXES || n < offsetof(fovea_command, target) + c.axis_count * sizeof(double)) {
        refusal = malformed(c.client_seq, fmt::format("command of {} bytes cannot hold {} axis values", n, c.axis_count));
        return false;
    }
    return true;
}

void CommandServer::on_packet(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    alignas(8) uint8_t buf[1024];
    for (;;) {
        ssize_t n = recv(fd, buf, sizeof buf, MSG_TRUNC);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
        if (n <= 0) {
            drop(fd);
            return;
        }
        fovea_command c;
        fovea_command_reply r;
        if (size_t(n) > sizeof buf) r = malformed(0, fmt::format("command of {} bytes is too long", n));
        else if (decode(buf, size_t(n), c, r)) r = handler_(c, it->second.peer, it->second.id);
        if (send(fd, &r, sizeof r, MSG_NOSIGNAL) < 0 && errno != EAGAIN) {
            drop(fd);
            return;
        }
    }
}

} // namespace fovea

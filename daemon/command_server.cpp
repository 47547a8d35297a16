#include "command_server.h"

#include <poll.h>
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

// A read of 0 bytes on a seqpacket socket is an empty packet or the end of
// the connection: it ended only if the peer shut its side down and nothing
// more is queued (a peek then reads 0 too).
bool at_end(int fd) {
    pollfd p{fd, POLLRDHUP, 0};
    if (poll(&p, 1, 0) <= 0 || !(p.revents & (POLLRDHUP | POLLHUP | POLLERR))) return false;
    char c;
    return recv(fd, &c, 1, MSG_PEEK | MSG_DONTWAIT) <= 0;
}
constexpr uint32_t kReadEvents = EPOLLIN | EPOLLRDHUP;
// While a reply waits: only writability (EPOLLHUP and EPOLLERR come anyway).
// Not EPOLLRDHUP: a peer that shut down its side and reads nothing would
// report it on every round of the loop.
constexpr uint32_t kReplyWaits = EPOLLOUT;
} // namespace

CommandServer::CommandServer(EventLoop& loop, std::string path, Handler h, CloseHandler on_close,
                             uint64_t& next_session, ConnectionLimits limits)
    : loop_(loop), path_(std::move(path)), handler_(std::move(h)), on_close_(std::move(on_close)),
      next_session_(next_session), slots_("command", limits) {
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
    Peer peer = read_peer(fd);
    // Over the total or the per-uid cap: one refusal saying which (the new
    // socket's buffer is empty, so it fits), then the connection closes.
    if (const std::string why = slots_.take(peer); !why.empty()) {
        fovea_command_reply r = malformed(0, why);
        r.error = FOVEA_CMD_EQUEUE;
        (void)!send(fd, &r, sizeof r, MSG_NOSIGNAL | MSG_DONTWAIT);
        close(fd);
        return;
    }
    sessions_[fd] = Session{++next_session_, std::move(peer)};
    loop_.add(fd, kReadEvents, [this, fd](uint32_t) {
        auto it = sessions_.find(fd);
        if (it == sessions_.end()) return;
        if (it->second.waiting) flush(fd);
        else on_packet(fd);
    });
}

void CommandServer::drop(int fd) {
    auto it = sessions_.find(fd);
    if (it == sessions_.end()) return;
    uint64_t id = it->second.id;
    slots_.give_back(it->second.peer);
    loop_.remove(fd);
    close(fd);
    sessions_.erase(it);
    on_close_(id);
}

void CommandServer::expire(int64_t now) {
    std::vector<int> stalled;
    for (const auto& [fd, s] : sessions_)
        if (s.waiting && slots_.stalled(s.waiting_since_ns, now)) stalled.push_back(fd);
    // The peer cannot be told in a reply: its full receive queue is what
    // stalled. It reads ECONNRESET (its commands went unread), the replies
    // queued before, then end of file.
    for (int fd : stalled) {
        log_warn("command connection of {} closed: replies not read for {} s", sessions_[fd].peer.describe(),
                 double(slots_.limits().stall_ns) / 1e9);
        drop(fd);
    }
}

// A reply the socket does not take now (the client reads too slowly) waits
// in s.reply, and no further command is read until it went out: replies stay
// one per command and in order, and the client's own sends block on the
// kernel's queue. False: not sent (waiting, or the session was dropped).
bool CommandServer::send_reply(int fd, Session& s, const fovea_command_reply& r) {
    for (;;) {
        ssize_t n = send(fd, &r, sizeof r, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n == ssize_t(sizeof r)) return true;
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            s.waiting = true;
            s.reply = r;
            s.waiting_since_ns = mono_ns();
            loop_.modify(fd, kReplyWaits);
            return false;
        }
        drop(fd); // peer gone
        return false;
    }
}

void CommandServer::flush(int fd) {
    Session& s = sessions_.at(fd);
    const int64_t since = s.waiting_since_ns;
    s.waiting = false;
    loop_.modify(fd, kReadEvents);
    if (send_reply(fd, s, s.reply)) {
        on_packet(fd); // the commands that waited meanwhile
        return;
    }
    auto it = sessions_.find(fd);
    if (it != sessions_.end()) it->second.waiting_since_ns = since; // no progress: the stall clock runs on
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
        if (n < 0 || (n == 0 && at_end(fd))) {
            drop(fd);
            return;
        }
        fovea_command c;
        fovea_command_reply r;
        if (size_t(n) > sizeof buf) r = malformed(0, fmt::format("command of {} bytes is too long", n));
        else if (decode(buf, size_t(n), c, r)) r = handler_(c, it->second.peer, it->second.id);
        if (!send_reply(fd, it->second, r)) return;
    }
}

} // namespace fovea

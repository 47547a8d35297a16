#include "systemd_notify.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace fovea {

namespace {

constexpr int kListenFdsStart = 3; // SD_LISTEN_FDS_START

int64_t env_int(const char* name) {
    const char* v = getenv(name);
    if (!v || !*v) return -1;
    char* end = nullptr;
    long long n = strtoll(v, &end, 10);
    return (end && *end == 0 && n >= 0) ? n : -1;
}

bool is_listening_unix_stream(int fd, const std::string& path) {
    int type = 0, listening = 0;
    socklen_t len = sizeof type;
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_STREAM) return false;
    len = sizeof listening;
    if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || !listening) return false;
    sockaddr_un a{};
    len = sizeof a;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0 || a.sun_family != AF_UNIX) return false;
    return std::strncmp(a.sun_path, path.c_str(), sizeof a.sun_path) == 0;
}

} // namespace

SystemdNotifier::SystemdNotifier() {
    const char* s = getenv("NOTIFY_SOCKET");
    if (s && (*s == '/' || *s == '@')) socket_ = s;
    int64_t usec = env_int("WATCHDOG_USEC");
    int64_t pid = env_int("WATCHDOG_PID");
    if (usec > 0 && (pid < 0 || pid == getpid())) watchdog_ns_ = usec * 1000;
}

void SystemdNotifier::send(const std::string& message) const {
    if (socket_.empty()) return;
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    size_t n = std::min(socket_.size(), sizeof a.sun_path - 1);
    std::memcpy(a.sun_path, socket_.data(), n);
    if (a.sun_path[0] == '@') a.sun_path[0] = 0; // abstract namespace
    int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return;
    // Best effort: a manager that is gone must not stop the daemon.
    (void)!sendto(fd, message.data(), message.size(), MSG_NOSIGNAL, reinterpret_cast<sockaddr*>(&a),
                  socklen_t(offsetof(sockaddr_un, sun_path) + n));
    close(fd);
}

void SystemdNotifier::watchdog_tick(int64_t now_ns) {
    if (watchdog_ns_ <= 0 || now_ns - last_ping_ns_ < watchdog_ns_ / 2) return;
    last_ping_ns_ = now_ns;
    send("WATCHDOG=1");
}

int take_activated_socket(const std::string& path) {
    int64_t pid = env_int("LISTEN_PID");
    int64_t fds = env_int("LISTEN_FDS");
    if (pid != getpid() || fds <= 0) return -1;
    unsetenv("LISTEN_PID");
    unsetenv("LISTEN_FDS");
    unsetenv("LISTEN_FDNAMES");
    int found = -1;
    for (int fd = kListenFdsStart; fd < kListenFdsStart + fds; ++fd) {
        if (found < 0 && is_listening_unix_stream(fd, path)) {
            found = fd;
        } else {
            close(fd); // not ours: do not leak it into the device threads
        }
    }
    if (found < 0)
        throw std::runtime_error(fmt::format(
            "socket activation passed {} socket(s) but none listens on {} (the unit's ListenStream= and "
            "fovead's --runtime-dir disagree)", fds, path));
    int fl = fcntl(found, F_GETFL);
    fcntl(found, F_SETFL, fl | O_NONBLOCK);
    fcntl(found, F_SETFD, FD_CLOEXEC);
    return found;
}

} // namespace fovea

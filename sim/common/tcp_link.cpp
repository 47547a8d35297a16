#include "tcp_link.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace fovea::sim {

TcpLink::TcpLink(std::string host, int port) : host_(std::move(host)), port_(port) {}

TcpLink::~TcpLink() {
    hangup();
    if (listen_ >= 0) ::close(listen_);
}

void TcpLink::open() {
    if (listen_ >= 0) return;
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    int one = 1;
    setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port_));
    inet_pton(AF_INET, host_.c_str(), &a.sin_addr);
    if (listen_ < 0 || ::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_, 4) != 0)
        throw std::runtime_error(fmt::format("replay: listen on {}:{}: {}", host_, port_, std::strerror(errno)));
    socklen_t l = sizeof a;
    getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &l);
    port_ = ntohs(a.sin_port);
}

void TcpLink::hangup() {
    if (conn_ >= 0) ::close(conn_);
    conn_ = -1;
}

bool TcpLink::accept_host(int timeout_ms) {
    if (conn_ >= 0) return true;
    pollfd p{listen_, POLLIN, 0};
    if (listen_ < 0 || ::poll(&p, 1, timeout_ms) <= 0) return false;
    conn_ = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
    int one = 1;
    if (conn_ >= 0) setsockopt(conn_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return conn_ >= 0;
}

bool TcpLink::write_all(const void* p, size_t n) {
    if (!accept_host(1500)) return false;
    const char* c = static_cast<const char*>(p);
    for (size_t off = 0; off < n;) {
        const ssize_t k = ::send(conn_, c + off, n - off, MSG_NOSIGNAL);
        if (k > 0) {
            off += size_t(k);
            continue;
        }
        if (k < 0 && errno == EINTR) continue;
        hangup(); // the host went; it may come back
        return false;
    }
    return true;
}

size_t TcpLink::read_some(void* p, size_t n, int timeout_ms) {
    if (!accept_host(timeout_ms)) return 0;
    pollfd pf{conn_, POLLIN, 0};
    if (::poll(&pf, 1, timeout_ms) <= 0) return 0;
    const ssize_t k = ::recv(conn_, p, n, 0);
    if (k <= 0) {
        hangup(); // the host closed its end
        return 0;
    }
    return size_t(k);
}

} // namespace fovea::sim

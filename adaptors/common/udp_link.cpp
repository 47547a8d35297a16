#include "udp_link.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "adaptor.h"
#include "foundation/clock.h"

namespace fovea {

sockaddr_in resolve_ipv4(const std::string& host, uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    if (host.empty() || host == "0.0.0.0") {
        a.sin_addr.s_addr = htonl(INADDR_ANY);
        return a;
    }
    if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1) return a;
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res);
    if (rc != 0 || !res)
        throw DeviceError(fmt::format("cannot resolve host '{}': {}", host, gai_strerror(rc)));
    a.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
    freeaddrinfo(res);
    return a;
}

UdpLink::UdpLink(const std::string& local_host, uint16_t local_port, const std::string& peer_host,
                 uint16_t peer_port) {
    sockaddr_in local = resolve_ipv4(local_host, local_port);
    peer_ = resolve_ipv4(peer_host, peer_port);
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw DeviceError(fmt::format("udp socket: {}", std::strerror(errno)), errno);
    // No SO_REUSEADDR: on Linux it would let any process bind the same UDP
    // port too and take the tracker's datagrams (the last one bound gets them).
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0) {
        int e = errno;
        ::close(fd_);
        fd_ = -1;
        throw DeviceError(fmt::format("udp bind {}:{}: {}", local_host, local_port, std::strerror(e)),
                          e);
    }
    desc_ = fmt::format("udp {}:{} -> {}:{}", local_host.empty() ? "0.0.0.0" : local_host,
                        this->local_port(), peer_host, peer_port);
}

UdpLink::~UdpLink() {
    if (fd_ >= 0) ::close(fd_);
}

uint16_t UdpLink::local_port() const {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    return ntohs(a.sin_port);
}

size_t UdpLink::recv(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) {
    pollfd p{fd_, POLLIN, 0};
    int r = ::poll(&p, 1, timeout_ms);
    if (r < 0) {
        if (errno == EINTR) return 0;
        throw DeviceError(fmt::format("{}: poll: {}", desc_, std::strerror(errno)), errno);
    }
    if (r == 0) return 0;
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_len);
    if (t_ns) *t_ns = mono_ns();
    // Only the configured tracker host speaks on this port (any source port:
    // the tracker's data port need not be its command port). A datagram from
    // elsewhere (forged gaze, an injected ET_CAL) is dropped and counted.
    if (n >= 0 && from.sin_addr.s_addr != peer_.sin_addr.s_addr) {
        ++foreign_;
        return 0;
    }
    if (n >= 0) return size_t(n);
    // ECONNREFUSED: an ICMP port-unreachable for an earlier send (the tracker
    // is not there yet); that is not fatal for a connectionless link.
    if (errno == EAGAIN || errno == EINTR || errno == ECONNREFUSED) return 0;
    throw DeviceError(fmt::format("{}: recv: {}", desc_, std::strerror(errno)), errno);
}

void UdpLink::send(std::span<const uint8_t> d) {
    ssize_t n = ::sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&peer_),
                         sizeof peer_);
    if (n < 0 && errno != ECONNREFUSED)
        throw DeviceError(fmt::format("{}: send: {}", desc_, std::strerror(errno)), errno);
}

std::string UdpLink::describe() const { return desc_; }

} // namespace fovea

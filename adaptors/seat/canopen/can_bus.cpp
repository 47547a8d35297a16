#include "canopen/can_bus.h"
#include "canopen/candump_log.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "adaptor.h"
#include "foundation/clock.h"

namespace fovea::seat_canopen {

namespace {
can_frame to_kernel(const CanFrame& f) {
    can_frame k{};
    k.can_id = f.id & CAN_SFF_MASK;
    k.len = f.len > 8 ? 8 : f.len;
    std::memcpy(k.data, f.data, 8);
    return k;
}

sockaddr_un unix_addr(const std::string& path) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.size() >= sizeof a.sun_path) throw std::runtime_error("CAN bus path too long: " + path);
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    return a;
}
} // namespace

CanBus::~CanBus() {
    if (fd_ >= 0) ::close(fd_);
}

bool CanBus::send(const CanFrame& f) {
    const can_frame k = to_kernel(f);
    const ssize_t n = ::send(fd_, &k, sizeof k, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == ssize_t(sizeof k)) {
        if (log_) log_->frame(mono_ns(), f, true);
        return true;
    }
    if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) return false;
    throw DeviceError(fmt::format("{}: send: {}", name_, n < 0 ? std::strerror(errno) : "short write"),
                      uint32_t(n < 0 ? errno : EIO));
}

bool CanBus::recv(CanFrame& f, int timeout_ms, int64_t* t_ns) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r == 0) return false;
    if (r < 0) {
        if (errno == EINTR) return false;
        throw DeviceError(fmt::format("{}: poll: {}", name_, std::strerror(errno)), uint32_t(errno));
    }
    can_frame k{};
    const ssize_t n = ::recv(fd_, &k, sizeof k, MSG_DONTWAIT);
    if (t_ns) *t_ns = mono_ns();
    if (n == 0) throw DeviceError(name_ + ": the other end closed the bus", EPIPE);
    if (n < 0) {
        if (errno == EAGAIN) return false;
        throw DeviceError(fmt::format("{}: recv: {}", name_, std::strerror(errno)), uint32_t(errno));
    }
    if (n != ssize_t(sizeof k) || (k.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) || k.len > 8)
        return false; // not a standard data frame: not CANopen's
    f.id = k.can_id & CAN_SFF_MASK;
    f.len = k.len;
    std::memcpy(f.data, k.data, 8);
    if (log_) log_->frame(t_ns ? *t_ns : mono_ns(), f, false);
    return true;
}

std::pair<std::unique_ptr<CanBus>, std::unique_ptr<CanBus>> CanBus::pair() {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0)
        throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
    return {std::make_unique<CanBus>(sv[0], "pair:a"), std::make_unique<CanBus>(sv[1], "pair:b")};
}

bool valid_bus_spec(const std::string& s, std::string* why) {
    if ((s.rfind("socketcan:", 0) == 0 && s.size() > 10 && s.size() - 10 < IFNAMSIZ) ||
        (s.rfind("unix:", 0) == 0 && s.size() > 5 && s.size() - 5 < sizeof(sockaddr_un::sun_path)))
        return true;
    if (why) *why = "expected \"socketcan:IFACE\" (e.g. socketcan:can0) or \"unix:PATH\" (the test bus)";
    return false;
}

std::unique_ptr<CanBus> open_can_bus(const std::string& spec) {
    if (spec.rfind("socketcan:", 0) == 0) {
        const std::string iface = spec.substr(10);
        const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
        if (fd < 0) throw DeviceError(fmt::format("{}: socket(PF_CAN): {} (no SocketCAN in this kernel?)", spec, std::strerror(errno)), uint32_t(errno));
        ifreq ifr{};
        std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
        if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
            const int e = errno;
            ::close(fd);
            throw DeviceError(fmt::format("{}: no such CAN interface: {}", spec, std::strerror(e)), uint32_t(e));
        }
        sockaddr_can a{};
        a.can_family = AF_CAN;
        a.can_ifindex = ifr.ifr_ifindex;
        if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
            const int e = errno;
            ::close(fd);
            throw DeviceError(fmt::format("{}: bind: {}", spec, std::strerror(e)), uint32_t(e));
        }
        return std::make_unique<CanBus>(fd, spec);
    }
    if (spec.rfind("unix:", 0) == 0) {
        const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
        if (fd < 0) throw DeviceError(fmt::format("{}: socket: {}", spec, std::strerror(errno)), uint32_t(errno));
        sockaddr_un a = unix_addr(spec.substr(5));
        if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
            const int e = errno;
            ::close(fd);
            throw DeviceError(fmt::format("{}: connect: {}", spec, std::strerror(e)), uint32_t(e));
        }
        return std::make_unique<CanBus>(fd, spec);
    }
    std::string why;
    valid_bus_spec(spec, &why);
    throw DeviceError(fmt::format("bus '{}': {}", spec, why), EINVAL);
}

UnixCanListener::UnixCanListener(const std::string& spec) {
    if (spec.rfind("unix:", 0) != 0) throw std::runtime_error("the emulator serves a unix:PATH bus, not '" + spec + "'");
    path_ = spec.substr(5);
    fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    sockaddr_un a = unix_addr(path_);
    ::unlink(path_.c_str());
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0 || ::listen(fd_, 4) < 0) {
        const int e = errno;
        if (fd_ >= 0) ::close(fd_); // a throwing constructor runs no destructor
        throw std::runtime_error(fmt::format("{}: {}", spec, std::strerror(e)));
    }
}

UnixCanListener::~UnixCanListener() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
}

std::unique_ptr<CanBus> UnixCanListener::accept(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return nullptr;
    const int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) return nullptr;
    return std::make_unique<CanBus>(c, "unix:" + path_ + " (host)");
}

} // namespace fovea::seat_canopen

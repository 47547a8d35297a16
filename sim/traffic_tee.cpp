#include "traffic_tee.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>

#include "foundation/clock.h"

namespace fovea::sim {

namespace {
bool write_fd(int fd, const uint8_t* p, size_t n) {
    for (size_t off = 0; off < n;) {
        const ssize_t k = ::write(fd, p + off, n - off);
        if (k > 0) {
            off += size_t(k);
        } else if (k < 0 && (errno == EAGAIN || errno == EINTR)) {
            pollfd pf{fd, POLLOUT, 0};
            ::poll(&pf, 1, 50);
        } else {
            return false;
        }
    }
    return true;
}
} // namespace

bool modbus_read_reply(std::span<const uint8_t> c, bool tcp) {
    if (tcp) // MBAP (7) + FC + byte count + data; the MBAP length counts unit id onwards
        return c.size() >= 9 && (c[7] == 0x03 || c[7] == 0x04) && size_t((c[4] << 8) | c[5]) + 6 == c.size();
    return c.size() >= 5 && (c[1] == 0x03 || c[1] == 0x04) && size_t(c[2]) + 5 == c.size(); // slave FC n data CRC
}

TrafficTee::TrafficTee(TeeOptions o) : o_(std::move(o)), pty_(o_.link), tcp_(o_.tcp) {}

TrafficTee::~TrafficTee() { close_device(); }

void TrafficTee::open_log(const std::string& path, LogHeader h) {
    h.mono_start_ns = mono_ns();
    log_ = std::make_unique<DeviceLogWriter>(path, h, false);
}

void TrafficTee::start() {
    if (tcp_) {
        host_tcp_ = std::make_unique<TcpLink>("127.0.0.1", 0);
        host_tcp_->open();
    } else {
        pty_.open();
    }
}

std::string TrafficTee::path() const { return pty_.path(); }
int TrafficTee::port() const { return host_tcp_ ? host_tcp_->port() : 0; }

void TrafficTee::end_after(std::function<bool(std::span<const uint8_t>)> last) {
    last_ = std::move(last);
    ending_ = true;
}

bool TrafficTee::connect_device() {
    if (dev_ >= 0) return true;
    if (!tcp_) {
        dev_ = ::open(o_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
        if (dev_ < 0) return false;
        termios t{};
        if (tcgetattr(dev_, &t) == 0) {
            cfmakeraw(&t);
            tcsetattr(dev_, TCSANOW, &t);
        }
        return true;
    }
    const size_t colon = o_.device.rfind(':');
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(std::atoi(o_.device.c_str() + colon + 1)));
    inet_pton(AF_INET, o_.device.substr(0, colon).c_str(), &a.sin_addr);
    dev_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    int one = 1;
    setsockopt(dev_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (::connect(dev_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        close_device();
        return false;
    }
    return true;
}

void TrafficTee::close_device() {
    if (dev_ >= 0) ::close(dev_);
    dev_ = -1;
}

void TrafficTee::run(const std::atomic<bool>& stop) {
    uint8_t buf[4096];
    bool logging = true, had_host = false, host_gone = false;
    auto log = [&](LogDir d, int64_t t, const uint8_t* p, size_t n) {
        if (logging && log_) log_->write(t, d, std::span<const uint8_t>(p, n));
    };
    while (!stop.load()) {
        if (!connect_device()) {
            sleep_for_ns(10'000'000);
            continue;
        }
        // host -> device
        size_t n = 0;
        if (tcp_) {
            n = host_tcp_->read_some(buf, sizeof buf, 2);
        } else {
            n = pty_.read_some(buf, sizeof buf, 2);
        }
        if (tcp_) {
            if (host_tcp_->connected() && !had_host) {
                if (host_gone && logging && log_) log_->event(mono_ns(), "reopen"); // the host is back
                had_host = true, host_gone = false;
            } else if (!host_tcp_->connected() && had_host) {
                close_device(); // the host closed: its next connection gets a fresh one
                had_host = false, host_gone = true;
                continue;
            }
        }
        if (n) {
            log(LogDir::ToDevice, mono_ns(), buf, n);
            if (!write_fd(dev_, buf, n) && tcp_) close_device();
        }
        // device -> host
        pollfd p{dev_, POLLIN, 0};
        if (::poll(&p, 1, n ? 0 : 2) > 0) {
            const ssize_t k = ::read(dev_, buf, sizeof buf);
            const int64_t t = mono_ns();
            if (k <= 0) {
                if (tcp_) { // the device hung up
                    if (logging && log_) log_->event(t, "hangup");
                    host_tcp_->hangup();
                    close_device();
                }
                continue;
            }
            log(LogDir::ToHost, t, buf, size_t(k));
            // The last logged chunk: say so before the host can act on it.
            if (logging && ending_.load() && last_ && last_(std::span<const uint8_t>(buf, size_t(k)))) {
                logging = false;
                ended_ = true;
            }
            if (tcp_) host_tcp_->write_all(buf, size_t(k));
            else pty_.write_all(buf, size_t(k));
        }
    }
}

} // namespace fovea::sim

#include "serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "adaptor.h"
#include "foundation/clock.h"

namespace fovea {
namespace {

speed_t speed_of(int baud) {
    switch (baud) {
    case 50: return B50;
    case 75: return B75;
    case 110: return B110;
    case 134: return B134;
    case 150: return B150;
    case 200: return B200;
    case 300: return B300;
    case 600: return B600;
    case 1200: return B1200;
    case 1800: return B1800;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default: return B0;
    }
}

} // namespace

bool baud_supported(int baud) { return speed_of(baud) != B0; }

bool parse_framing(const std::string& t, SerialSettings& s) {
    if (t.size() != 3) return false;
    if (t[0] < '5' || t[0] > '8') return false;
    char p = char(std::toupper(static_cast<unsigned char>(t[1])));
    if (p != 'N' && p != 'E' && p != 'O') return false;
    if (t[2] != '1' && t[2] != '2') return false;
    s.data_bits = t[0] - '0';
    s.parity = p;
    s.stop_bits = t[2] - '0';
    return true;
}

SerialPort::SerialPort(const std::string& path, const SerialSettings& s) : path_(path), s_(s) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0)
        throw DeviceError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)), errno);
    termios tio{};
    if (tcgetattr(fd_, &tio) != 0) {
        int e = errno;
        ::close(fd_);
        fd_ = -1;
        throw DeviceError(fmt::format("{}: not a serial line: {}", path, std::strerror(e)), e);
    }
    cfmakeraw(&tio);
    tio.c_cflag &= ~(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag |= s.data_bits == 5 ? CS5 : s.data_bits == 6 ? CS6 : s.data_bits == 7 ? CS7 : CS8;
    if (s.parity != 'N') tio.c_cflag |= PARENB | (s.parity == 'O' ? PARODD : 0);
    if (s.stop_bits == 2) tio.c_cflag |= CSTOPB;
    if (s.rtscts) tio.c_cflag |= CRTSCTS;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    speed_t sp = speed_of(s.baud);
    if (sp == B0 || cfsetispeed(&tio, sp) != 0 || cfsetospeed(&tio, sp) != 0 ||
        tcsetattr(fd_, TCSANOW, &tio) != 0) {
        int e = errno;
        ::close(fd_);
        fd_ = -1;
        throw DeviceError(fmt::format("{}: cannot set {} baud {}{}{}: {}", path, s.baud, s.data_bits,
                                      s.parity, s.stop_bits, std::strerror(e)),
                          e);
    }
    // Exclusive use, as gpsd does; a pty may refuse it, which is harmless.
    (void)ioctl(fd_, TIOCEXCL);
}

SerialPort::~SerialPort() {
    if (fd_ >= 0) ::close(fd_);
}

size_t SerialPort::read(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) {
    pollfd p{fd_, POLLIN, 0};
    int r = ::poll(&p, 1, timeout_ms);
    if (r < 0) {
        if (errno == EINTR) return 0;
        throw DeviceError(fmt::format("{}: poll: {}", path_, std::strerror(errno)), errno);
    }
    if (r == 0) return 0;
    ssize_t n = ::read(fd_, buf.data(), buf.size());
    if (t_ns) *t_ns = mono_ns();
    if (n > 0) return size_t(n);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    if (n == 0 || (p.revents & POLLHUP))
        throw DeviceError(fmt::format("{}: device hung up (EOF)", path_), EPIPE);
    throw DeviceError(fmt::format("{}: read: {}", path_, std::strerror(errno)), errno);
}

void SerialPort::write(std::span<const uint8_t> bytes) {
    size_t off = 0;
    int64_t deadline = mono_ns() + 2'000'000'000;
    while (off < bytes.size()) {
        ssize_t n = ::write(fd_, bytes.data() + off, bytes.size() - off);
        if (n > 0) {
            off += size_t(n);
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
            if (mono_ns() > deadline)
                throw DeviceError(fmt::format("{}: write stalled for 2 s", path_), ETIMEDOUT);
            pollfd p{fd_, POLLOUT, 0};
            (void)::poll(&p, 1, 100);
            continue;
        }
        throw DeviceError(fmt::format("{}: write: {}", path_, std::strerror(errno)), errno);
    }
}

bool SerialPort::set_rts(bool on) {
    int bit = TIOCM_RTS;
    return ioctl(fd_, on ? TIOCMBIS : TIOCMBIC, &bit) == 0;
}

void SerialPort::flush_input() { (void)tcflush(fd_, TCIFLUSH); }

std::string SerialPort::describe() const {
    return fmt::format("{} {} {}{}{}{}", path_, s_.baud, s_.data_bits, s_.parity, s_.stop_bits,
                       s_.rtscts ? " rtscts" : "");
}

} // namespace fovea

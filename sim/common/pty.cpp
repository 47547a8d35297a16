#include "pty.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace fovea::sim {

Pty::Pty(std::string link) : link_(std::move(link)) {}

Pty::~Pty() {
    hangup();
    if (!link_.empty()) ::unlink(link_.c_str());
}

void Pty::open() {
    hangup();
    master_ = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0)
        throw std::runtime_error(std::string("posix_openpt: ") + std::strerror(errno));
    char name[128];
    if (ptsname_r(master_, name, sizeof name) != 0)
        throw std::runtime_error(std::string("ptsname: ") + std::strerror(errno));
    slave_path_ = name;
    slave_keep_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_keep_ >= 0) {
        termios t{};
        tcgetattr(slave_keep_, &t);
        cfmakeraw(&t);
        tcsetattr(slave_keep_, TCSANOW, &t);
    }
    int fl = fcntl(master_, F_GETFL);
    fcntl(master_, F_SETFL, fl | O_NONBLOCK);
    if (!link_.empty()) {
        std::string tmp = link_ + ".tmp";
        ::unlink(tmp.c_str());
        if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), link_.c_str()) != 0)
            throw std::runtime_error("cannot link " + link_ + ": " + std::strerror(errno));
    }
}

void Pty::hangup() {
    if (slave_keep_ >= 0) ::close(slave_keep_);
    if (master_ >= 0) {
        ::close(master_);
        // The link goes with the line (as a USB adaptor's node does): a host
        // that retries meanwhile gets ENOENT, never a pts another process got.
        if (!link_.empty()) ::unlink(link_.c_str());
    }
    slave_keep_ = master_ = -1;
}

bool Pty::write_all(const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    size_t off = 0;
    while (off < n) {
        if (master_ < 0) return false;
        ssize_t k = ::write(master_, c + off, n - off);
        if (k > 0) {
            off += size_t(k);
            continue;
        }
        if (k < 0 && (errno == EAGAIN || errno == EINTR)) {
            pollfd pf{master_, POLLOUT, 0};
            ::poll(&pf, 1, 50);
            continue;
        }
        return false;
    }
    return true;
}

size_t Pty::read_some(void* p, size_t n, int timeout_ms) {
    if (master_ < 0) return 0;
    pollfd pf{master_, POLLIN, 0};
    if (::poll(&pf, 1, timeout_ms) <= 0) return 0;
    ssize_t k = ::read(master_, p, n);
    return k > 0 ? size_t(k) : 0;
}

} // namespace fovea::sim

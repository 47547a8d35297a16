#include "unix_listener.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace fovea {

int listen_unix(const std::string& path, int type, const char* what) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) throw std::runtime_error(fmt::format("{} path too long: {}", what, path));
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    int fd = socket(AF_UNIX, type | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) throw std::runtime_error(fmt::format("{}: socket(AF_UNIX): {}", what, std::strerror(errno)));
    unlink(path.c_str()); // the lock file guarantees no live daemon owns it
    if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || chmod(path.c_str(), 0660) != 0 ||
        listen(fd, 16) != 0) {
        int e = errno;
        close(fd);
        throw std::runtime_error(fmt::format("{} {}: {}", what, path, std::strerror(e)));
    }
    return fd;
}

} // namespace fovea

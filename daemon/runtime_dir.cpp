#include "runtime_dir.h"

#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "fovea_names.h"
#include "fovea_os.h"

namespace fovea {

std::string resolve_runtime_dir(const std::string& flag) {
    if (!flag.empty()) return flag;
    char dir[PATH_MAX];
    fovea_default_runtime_dir(dir, sizeof dir);
    return dir;
}

std::string prepare_runtime_dir(const std::string& dir) {
    if (mkdir(dir.c_str(), 0750) != 0 && errno != EEXIST)
        throw std::runtime_error(fmt::format("runtime folder {}: {}", dir, std::strerror(errno)));
    char abs[PATH_MAX];
    if (!realpath(dir.c_str(), abs))
        throw std::runtime_error(fmt::format("runtime folder {}: {}", dir, std::strerror(errno)));
    return abs;
}

InstanceLock::InstanceLock(const std::string& runtime_dir) {
    std::string path = runtime_dir + "/" FOVEA_LOCK_FILE;
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0640);
    if (fd_ < 0) throw std::runtime_error(fmt::format("{}: {}", path, std::strerror(errno)));
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        char pid[32] = {};
        (void)!pread(fd_, pid, sizeof pid - 1, 0);
        close(fd_);
        fd_ = -1;
        throw std::runtime_error(fmt::format("another fovead (pid {}) already runs in {}",
                                             strtol(pid, nullptr, 10), runtime_dir));
    }
    std::string me = std::to_string(getpid()) + "\n";
    (void)!ftruncate(fd_, 0);
    (void)!pwrite(fd_, me.data(), me.size(), 0);
}

InstanceLock::~InstanceLock() {
    if (fd_ >= 0) close(fd_); // releases the flock; the file stays (harmless, reused)
}

} // namespace fovea

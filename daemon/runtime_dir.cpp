#include "runtime_dir.h"

#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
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
    // Clients trust whoever owns the folder, and anyone who may write in it
    // could plant a socket or a lock-file link: it must be ours and closed.
    int fd = open(abs, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    struct stat st {};
    if (fd < 0 || fstat(fd, &st) != 0) {
        int e = errno;
        if (fd >= 0) close(fd);
        throw std::runtime_error(fmt::format("runtime folder {}: {}", abs, std::strerror(e)));
    }
    if (st.st_uid != geteuid()) {
        close(fd);
        throw std::runtime_error(fmt::format("runtime folder {} belongs to uid {}, not to this daemon's uid {}: "
                                             "refusing it (clients would trust its owner)", abs, st.st_uid, geteuid()));
    }
    if ((st.st_mode & 07777) & ~0750u) {
        if (fchmod(fd, st.st_mode & 0750) != 0) {
            int e = errno;
            close(fd);
            throw std::runtime_error(fmt::format("runtime folder {}: mode {:o}, and chmod failed: {}", abs,
                                                 st.st_mode & 07777, std::strerror(e)));
        }
        std::fprintf(stderr, "fovead: runtime folder %s had mode %o: now %o\n", abs, unsigned(st.st_mode & 07777),
                     unsigned(st.st_mode & 0750));
    }
    close(fd);
    return abs;
}

namespace {

// The lock file, never through a link: O_NOFOLLOW, and a file that is not a
// plain one of ours with one name (a hard link to someone's file) is
// replaced instead of being opened and truncated.
int open_lock_file(const std::string& path) {
    for (int attempt = 0; attempt < 2; ++attempt) {
        int fd = open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0640);
        if (fd < 0 && errno != ELOOP) throw std::runtime_error(fmt::format("{}: {}", path, std::strerror(errno)));
        struct stat st {};
        if (fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == geteuid() && st.st_nlink == 1)
            return fd;
        if (fd >= 0) close(fd);
        std::fprintf(stderr, "fovead: %s is a link or not ours: replacing it\n", path.c_str());
        if (unlink(path.c_str()) != 0)
            throw std::runtime_error(fmt::format("{}: not a plain file of ours, and unlink failed: {}", path,
                                                 std::strerror(errno)));
    }
    throw std::runtime_error(fmt::format("{}: keeps being replaced by a link", path));
}

} // namespace

InstanceLock::InstanceLock(const std::string& runtime_dir) {
    std::string path = runtime_dir + "/" FOVEA_LOCK_FILE;
    fd_ = open_lock_file(path);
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

#include "segment_name.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "log.h"
#include "fovea_names.h"

namespace fovea {

namespace {

int open_fresh(const std::string& name) { return shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0640); }

// RUNTIME/segment says which name is in use; absent when it is the canonical one.
void point_clients_at(const std::string& runtime_dir, const std::string& name, bool canonical) {
    const std::string path = runtime_dir + "/" FOVEA_SEGMENT_FILE;
    if (canonical) {
        unlink(path.c_str());
        return;
    }
    const std::string tmp = path + ".new";
    unlink(tmp.c_str());
    int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    const std::string line = name + "\n";
    if (fd < 0 || write(fd, line.data(), line.size()) != ssize_t(line.size()) || fsync(fd) != 0 ||
        rename(tmp.c_str(), path.c_str()) != 0) {
        int e = errno;
        if (fd >= 0) close(fd);
        throw std::runtime_error(fmt::format("{}: {}", path, std::strerror(e)));
    }
    close(fd);
}

} // namespace

int create_segment_object(const std::string& runtime_dir, std::string& name) {
    char canonical[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(runtime_dir.c_str(), canonical);
    name = canonical;
    shm_unlink(canonical); // a stale segment from a crashed daemon goes away (only ours: /dev/shm is sticky)
    int fd = open_fresh(name);
    if (fd < 0 && errno == EEXIST) {
        struct stat st {};
        std::string path = std::string("/dev/shm") + canonical;
        stat(path.c_str(), &st);
        uint64_t r = 0;
        if (getrandom(&r, sizeof r, 0) != ssize_t(sizeof r))
            throw std::runtime_error(fmt::format("getrandom: {}", std::strerror(errno)));
        name = fmt::format("{}.{:016x}", canonical, r);
        log_warn("shared memory {} is held by uid {} (not this daemon's, uid {}): using {} and naming it in {}/{}",
                 canonical, st.st_uid, geteuid(), name, runtime_dir, FOVEA_SEGMENT_FILE);
        fd = open_fresh(name);
    }
    if (fd < 0) throw std::runtime_error(fmt::format("shm_open({}): {}", name, std::strerror(errno)));
    fchmod(fd, 0640); // owner + group, whatever the umask
    try {
        point_clients_at(runtime_dir, name, name == canonical);
    } catch (...) {
        close(fd);
        shm_unlink(name.c_str());
        throw;
    }
    return fd;
}

} // namespace fovea

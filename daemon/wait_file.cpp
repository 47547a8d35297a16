#include "wait_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace fovea {

WaitFile::WaitFile(const std::string& runtime_dir, uint64_t generation) : path_(runtime_dir + "/" FOVEA_WAIT_FILE) {
    unlink(path_.c_str()); // an old daemon's: its readers keep their mapping and follow the new generation
    int fd = open(path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0660);
    if (fd < 0) throw std::runtime_error(fmt::format("wait file {}: {}", path_, std::strerror(errno)));
    auto fail = [&](const char* what) {
        int e = errno;
        close(fd);
        unlink(path_.c_str());
        throw std::runtime_error(fmt::format("wait file {}: {}: {}", path_, what, std::strerror(e)));
    };
    if (fchmod(fd, 0660) != 0) fail("fchmod"); // group readers write it, whatever the umask
    if (ftruncate(fd, sizeof(fovea_wait_counts)) != 0) fail("ftruncate");
    void* p = mmap(nullptr, sizeof(fovea_wait_counts), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, fd, 0);
    if (p == MAP_FAILED) fail("mmap");
    close(fd);
    counts_ = static_cast<fovea_wait_counts*>(p);
    counts_->generation = generation;
    counts_->size = sizeof(fovea_wait_counts);
    counts_->slots = FOVEA_WAIT_SLOTS;
    __atomic_store_n(&counts_->magic, FOVEA_WAIT_MAGIC, __ATOMIC_RELEASE); // last: readers trust it
}

WaitFile::~WaitFile() {
    const uint64_t gen = counts_->generation;
    munmap(counts_, sizeof(fovea_wait_counts));
    // Only our own file: a newer daemon may have replaced it.
    int fd = open(path_.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return;
    fovea_wait_counts c;
    const bool ours = pread(fd, &c, sizeof c, 0) == ssize_t(sizeof c) && c.generation == gen;
    close(fd);
    if (ours) unlink(path_.c_str());
}

} // namespace fovea

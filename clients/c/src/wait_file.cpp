// The reader's side of counted waits (docs/protocol.md §4.5): map the
// daemon's wait file writable, so a reader can announce that it sleeps on a
// notify word and the daemon wakes only words someone sleeps on.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "client.h"

namespace fovea::client {

// Without the file (a 1.0 daemon, no write permission, a stale file or one
// not owned by the daemon's uid) the
// client simply does not announce: the daemon still wakes it, later.
void map_waits(fovea_client* c) {
    unmap_waits(c);
    if (!(c->layout.head.wait_flags & FOVEA_SHM_WAIT_COUNTED)) return; // the validated copy
    const std::string path = c->runtime_dir + "/" FOVEA_WAIT_FILE;
    int fd = open(path.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st;
    void* p = MAP_FAILED;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == c->owner &&
        size_t(st.st_size) >= sizeof(fovea_wait_counts))
        p = mmap(nullptr, sizeof(fovea_wait_counts), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) return;
    auto* w = static_cast<fovea_wait_counts*>(p);
    if (__atomic_load_n(&w->magic, __ATOMIC_ACQUIRE) != FOVEA_WAIT_MAGIC || w->generation != c->generation) {
        munmap(p, sizeof(fovea_wait_counts));
        return;
    }
    c->waits = w;
}

void unmap_waits(fovea_client* c) {
    if (c->waits) munmap(c->waits, sizeof(fovea_wait_counts));
    c->waits = nullptr;
}

uint32_t* wait_count(const fovea_client* c, uint32_t stream) {
    return c->waits && stream < FOVEA_WAIT_SLOTS ? &c->waits->waiters[stream] : nullptr;
}

} // namespace fovea::client

// The wait file (docs/protocol.md §4.5, counted waits): readers announce
// there that they sleep on a stream's notify word, so the publish path makes
// the FUTEX_WAKE syscall only when someone sleeps. The only shared memory the
// daemon lets readers write; it trusts nothing in it but "non-zero".
#pragma once

#include <cstdint>
#include <string>

#include "fovea_protocol.h"

namespace fovea {

class WaitFile {
public:
    // Creates RUNTIME/wait for segment generation gen (replacing an old one,
    // never following a symlink), mode 0660. Throws std::runtime_error.
    WaitFile(const std::string& runtime_dir, uint64_t generation);
    ~WaitFile();
    WaitFile(const WaitFile&) = delete;
    WaitFile& operator=(const WaitFile&) = delete;

    // Some reader announced a sleep on stream id's notify word (or any).
    // Sequentially consistent: after the publish's notify increment, a reader
    // that announced before it is seen here, one that announces after it sees
    // the new record (the Dekker pair in fovea_ring.h).
    bool waited(uint32_t id) const {
        return id >= FOVEA_WAIT_SLOTS || __atomic_load_n(&counts_->waiters[id], __ATOMIC_SEQ_CST) != 0;
    }
    bool waited_any() const { return __atomic_load_n(&counts_->any, __ATOMIC_SEQ_CST) != 0; }
    const std::string& path() const { return path_; }

private:
    std::string path_;
    fovea_wait_counts* counts_ = nullptr;
};

} // namespace fovea

// The runtime folder: where the control socket and lock file live and what
// names the shared-memory segment. --runtime-dir, else $FOVEA_RUNTIME_DIR,
// else $XDG_RUNTIME_DIR/fovea, else /run/fovea.
#pragma once

#include <string>

namespace fovea {

std::string resolve_runtime_dir(const std::string& flag);
// Creates the folder (0750) if needed and returns its absolute path. An
// existing one must be this uid's; a mode beyond 0750 is narrowed to it.
std::string prepare_runtime_dir(const std::string& dir);

// Holds RUNTIME/fovead.lock with flock: one daemon per runtime folder.
class InstanceLock {
public:
    explicit InstanceLock(const std::string& runtime_dir); // throws if another daemon holds it
    ~InstanceLock();
    InstanceLock(const InstanceLock&) = delete;
    InstanceLock& operator=(const InstanceLock&) = delete;

private:
    int fd_ = -1;
};

} // namespace fovea

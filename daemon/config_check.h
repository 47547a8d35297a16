// `fovead --check-config FILE`: everything the daemon would refuse at start,
// every error at once. The loader stops at the first fault; the check removes
// the node at fault and validates again until nothing more is found, then
// tries the bind addresses and the control socket path the way start-up does.
#pragma once

#include <string>
#include <vector>

namespace fovea {

struct ConfigCheck {
    std::vector<std::string> errors;   // the daemon would refuse to start
    std::vector<std::string> warnings; // it would start, but something looks off
    size_t devices = 0;                // devices the file configures once valid
    bool complete = true;              // false: an error hid whatever follows it
};

// path empty = the built-in defaults. runtime_dir is the folder the daemon
// would use (its control socket path must fit a sockaddr_un).
ConfigCheck check_config(const std::string& path, const std::string& runtime_dir);

} // namespace fovea

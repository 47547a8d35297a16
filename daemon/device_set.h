// Builds every configured device's adaptor (so validating its options) and
// checks the set: at most one eye source and one head source per daemon.
#pragma once

#include <memory>
#include <vector>

#include "adaptor.h"
#include "config.h"

namespace fovea {

struct BuiltDevice {
    const DeviceEntry* entry;
    uint16_t id;
    std::unique_ptr<Adaptor> adaptor;
};

// Throws ConfigError naming the file, line and key at fault.
std::vector<BuiltDevice> build_devices(const DaemonConfig& cfg);

} // namespace fovea

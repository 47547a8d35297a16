// The driver table, built from drivers.def: every factory is declared here, so
// a new driver needs its folder and its one line there, nothing else.
#include <algorithm>

#include "adaptor.h"

namespace fovea {

#define FOVEA_DRIVER(name, description) std::unique_ptr<Adaptor> make_##name(const DeviceConfig& cfg);
#include "drivers.def"
#undef FOVEA_DRIVER

static const Driver kDrivers[] = {
#define FOVEA_DRIVER(name, description) {#name, description, &make_##name},
#include "drivers.def"
#undef FOVEA_DRIVER
};

std::span<const Driver> drivers() { return kDrivers; }

const Driver* find_driver(std::string_view name) {
    auto it = std::find_if(std::begin(kDrivers), std::end(kDrivers),
                           [&](const Driver& d) { return d.name == name; });
    return it == std::end(kDrivers) ? nullptr : &*it;
}

} // namespace fovea

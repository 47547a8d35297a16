// The driver table: every device kind fovead can own. One line per driver.
#include <algorithm>

#include "adaptor.h"
#include "synthetic/synthetic.h"

namespace fovea {

static const Driver kDrivers[] = {
    {"synthetic", "artificial gaze path: constant, random scanpath, scripted, binocular",
     &make_synthetic},
};

std::span<const Driver> drivers() { return kDrivers; }

const Driver* find_driver(std::string_view name) {
    auto it = std::find_if(std::begin(kDrivers), std::end(kDrivers),
                           [&](const Driver& d) { return d.name == name; });
    return it == std::end(kDrivers) ? nullptr : &*it;
}

} // namespace fovea

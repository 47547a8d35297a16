// A synthetic actuator: a 1..8 axis plant with limits and a rate limit
// (plant.h), taking set_target / stop / neutral through the daemon's command
// path and publishing its measured state on "actuator.state@NAME".
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_synthetic_actuator(const DeviceConfig& cfg);

} // namespace fovea

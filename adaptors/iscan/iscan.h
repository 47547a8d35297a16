// ISCAN serial eye tracker adaptor (seed 001: binocular ISCAN in an HMD).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_iscan(const DeviceConfig& cfg);

} // namespace fovea

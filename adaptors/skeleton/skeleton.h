// The skeleton driver: a made-up ASCII serial eye tracker, written as the
// template for new drivers (docs/drivers.md). Copy the folder, rename, add
// one line to adaptors/drivers.def.
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_skeleton(const DeviceConfig& cfg);

} // namespace fovea

// Ascension Flock of Birds head-tracker adaptor (seed 001).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_fob(const DeviceConfig& cfg);

} // namespace fovea

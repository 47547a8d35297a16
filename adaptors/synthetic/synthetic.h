// The synthetic tracker (seed 000's "artificial gaze path"): the observer
// model sampled at a configurable rate, with measurement noise.
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_synthetic(const DeviceConfig& cfg);

} // namespace fovea

// SMI iView X adaptor (Remote Command Language over UDP; seed 000).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_smi(const DeviceConfig& cfg);

} // namespace fovea

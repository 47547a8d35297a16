// Modbus RTU / TCP motion seat through libmodbus (a configurable register map).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_seat_modbus(const DeviceConfig& cfg);

} // namespace fovea

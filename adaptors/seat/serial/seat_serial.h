// RS-232 motion seat (SimTools/FlyPT output strings, optional feedback).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_seat_serial(const DeviceConfig& cfg);

} // namespace fovea

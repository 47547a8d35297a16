// CANopen CiA 402 motion seat: one drive per axis (SocketCAN or the test bus).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_seat_canopen(const DeviceConfig& cfg);

} // namespace fovea

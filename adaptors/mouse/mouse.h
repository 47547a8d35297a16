// Mouse-driven tracker (seed 000): the pointer as gaze, from evdev.
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_mouse(const DeviceConfig& cfg);

} // namespace fovea

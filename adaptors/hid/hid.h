// HID eye-tracker adaptor (usage page 0x12, HUTRR74).
#pragma once

#include <functional>
#include <memory>

#include "adaptor.h"
#include "hid_device.h"

namespace fovea {

std::unique_ptr<Adaptor> make_hid(const DeviceConfig& cfg);
// The same adaptor over an injected transport (tests: the emulator seam).
using HidOpener = std::function<std::unique_ptr<hid::HidDevice>()>;
std::unique_ptr<Adaptor> make_hid_with(const DeviceConfig& cfg, HidOpener opener);

} // namespace fovea

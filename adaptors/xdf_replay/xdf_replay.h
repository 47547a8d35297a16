// A replay source: plays the raw gaze and head streams of an XDF recording
// (`fovea record`) into the daemon as if a device delivered them, at 1×, N×
// or as fast as possible. The stage graph recomputes every derived stream,
// as gpsd replays its logs through its own decoders (docs/sessions.md).
#pragma once

#include <memory>

#include "adaptor.h"

namespace fovea {

std::unique_ptr<Adaptor> make_xdf_replay(const DeviceConfig& cfg);

} // namespace fovea

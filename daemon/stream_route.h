// "No such stream" in device routes and node wiring.
#pragma once

#include <cstdint>

#include "segment.h"

namespace fovea {
inline constexpr StreamId kNoStream = UINT32_MAX;
inline bool valid_stream_name(std::string_view n) { return stream_name_error(n).empty(); }
} // namespace fovea

// Protocol records as JSON (for --json) and as one human-readable line.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "fovea_protocol.h"

namespace fovea::cli {

// rec points at a record (of the given stream); decoded by its header's
// type, null JSON for a type this build does not know.
nlohmann::json record_json(uint32_t stream, const void* rec);
std::string record_line(uint32_t stream, const void* rec);
// "enabled|homed|controlled" for fovea_seat_state.flags.
std::string seat_flag_names(uint32_t flags);

} // namespace fovea::cli

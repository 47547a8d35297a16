// Protocol records as JSON (for --json) and as one human-readable line.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "fovea_protocol.h"

namespace fovea::cli {

// rec points at a record of the given stream; returns null JSON if unknown.
nlohmann::json record_json(uint32_t stream, const void* rec);
std::string record_line(uint32_t stream, const void* rec);

} // namespace fovea::cli

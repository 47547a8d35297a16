// The washout filter and the seat's shaper, offline, on the reference
// manoeuvre of docs/seat.md: one CSV row per 4 ms tick.
#pragma once

#include <string>

namespace fovea::bench {

// Writes the CSV to path; returns "" or the error.
std::string washout_csv(const std::string& path);

} // namespace fovea::bench

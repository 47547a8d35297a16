// What this machine allows, measured beside the Fovea phases under the same
// conditions: the latency targets are judged against it (docs/benchmarks.md).
#pragma once

#include <nlohmann/json.hpp>

#include "keep_awake.h"

namespace fovea::bench {

// {"futex_wake", "cache_line", "udp_loopback"}: stamp -> observe between two
// threads at rate_hz for `seconds` each, with no Fovea code in between;
// "timer": how late a timer sleep to each of those times returns.
nlohmann::json machine_floor(double seconds, double rate_hz, Awake keep_awake);

} // namespace fovea::bench

// fovea-bench-devices: decode cost per record for each codec, and the
// latency from an emulator's write into a pty to (a) a plain read of the
// slave, (b) the ISCAN adaptor's sample, (c) a shared-memory client of a real
// fovead. Prints JSON; not a test.
#pragma once

#include <nlohmann/json.hpp>

#include "keep_awake.h"

namespace fovea::bench {

nlohmann::json decode_cost(int records);
// keep_awake: how the CPUs are kept out of idle meanwhile (bench/common/keep_awake.h).
nlohmann::json pty_latency(int samples, double rate_hz, const std::string& bin_dir, Awake keep_awake);

} // namespace fovea::bench

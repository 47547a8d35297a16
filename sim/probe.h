// `fovea probe DEVICE` (seed 000's "device capability tests"): connects to a
// device, observes it for a few seconds, and prints what it claims (config
// and device reports: capabilities()) next to what it actually delivered,
// with a verdict per capability.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace fovea::sim {

// args: [--config FILE] [--seconds S] [--json] DEVICE [key=value ...]
// DEVICE is a [[device]] name in FILE, or a driver name whose table is
// built from the key=value pairs (TOML values: path="/dev/ttyUSB0").
int probe_main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

} // namespace fovea::sim

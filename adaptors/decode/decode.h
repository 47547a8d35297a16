// `fovea decode DEVICE [options] < raw` (like gpsd's gpsdecode): decodes a raw
// byte or line capture, or a Fovea device log, into one JSON object per
// record on out. Keys carry their unit (docs/decode.md). Garbage between
// records is skipped and counted on err. Exit status 0 unless the input
// could not be read or the options are wrong (2).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace fovea {

int decode_main(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
                std::ostream& err);
std::string decode_usage();

} // namespace fovea

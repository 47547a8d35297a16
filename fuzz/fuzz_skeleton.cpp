// The skeleton driver's codec (adaptors/skeleton/codec.*), as its adaptor
// feeds it: byte 0 = read size, the rest arrives in reads of that size. Every
// line ends as one good sample or one bad count (never both, never neither),
// and what it accepts is sane and survives its own encoding. A new driver
// copies this file with its codec (docs/drivers.md, "Tests").
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "fuzz_check.h"
#include "skeleton/codec.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const size_t chunk = 1 + data[0] % 64;
    std::span<const uint8_t> rest(data + 1, size - 1);
    skeleton::Decoder d;
    uint64_t samples = 0;
    for (size_t i = 0; i < rest.size(); i += chunk)
        d.feed(rest.subspan(i, std::min(chunk, rest.size() - i)), [&](const skeleton::Sample& s) {
            FUZZ_CHECK(std::isfinite(s.x_px) && std::isfinite(s.y_px) && std::fabs(s.x_px) <= 1e5);
            FUZZ_CHECK(s.pupil_mm >= 0 && s.pupil_mm <= 20);
            skeleton::Sample again;
            std::string line = skeleton::encode(s);
            FUZZ_CHECK(!line.empty() && line.back() == '\n');
            line.pop_back();
            FUZZ_CHECK(skeleton::parse_line(line, again)); // its own encoding parses
            FUZZ_CHECK(again.device_us == s.device_us && std::fabs(again.x_px - s.x_px) <= 0.0051 &&
                       std::fabs(again.y_px - s.y_px) <= 0.0051); // %.2f
            ++samples;
        });
    uint64_t lines = 0, oks = 0;
    size_t start = 0;
    for (size_t i = 0; i < rest.size(); ++i) { // the same lines, counted without the decoder
        if (rest[i] != '\n') continue;
        std::string_view l(reinterpret_cast<const char*>(rest.data()) + start, i - start);
        if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
        oks += l == "OK";
        ++lines;
        start = i + 1;
    }
    FUZZ_CHECK(d.good() == samples);
    FUZZ_CHECK(d.good() + d.bad() + oks == lines);
    return 0;
}

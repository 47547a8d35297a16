// The serial seat codec (adaptors/seat/serial/codec.*): the device's
// feedback string (SimTools/FlyPT convention) as the adaptor decodes it from
// the serial line. Byte 0: the format (bits 0-1: binary, decimal, hex) and
// bits (8 + byte 0 / 4 % 9); byte 1: the read size; then a feedback template up to the first
// newline (what `feedback = "..."` holds, checked as the configuration
// checks it); the rest is what the line delivers, in reads of that size.
// Checks: every frame's axes are finite and inside the wire's scale; the
// decoder counts the frames it gives; in binary and hex (fixed widths) a
// decoded frame encodes to bytes that decode to the same frame.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.h"
#include "serial/codec.h"

using namespace fovea::seat_serial;

namespace {
bool same(const Frame& a, const Frame& b) {
    return std::memcmp(a.axis, b.axis, sizeof a.axis) == 0 && a.status == b.status && a.fault == b.fault;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 3) return 0;
    Encoding e;
    e.format = Format((data[0] & 3) % 3);
    e.scale.bits = 8 + (data[0] >> 2) % 9;
    const size_t chunk = 1 + data[1] % 64;
    const std::string_view rest(reinterpret_cast<const char*>(data + 2), size - 2);
    const size_t nl = rest.find('\n');
    if (nl == std::string_view::npos) return 0;
    std::vector<Token> tpl;
    std::string err;
    if (!compile(rest.substr(0, nl), tpl, &err, true)) {
        FUZZ_CHECK(!err.empty()); // a refusal says why
        return 0;
    }
    // The configuration's rules for a feedback template (seat_serial.cpp).
    if (tpl.empty() || (e.format == Format::Decimal && tpl.back().kind != Token::Literal)) return 0;
    const std::span<const uint8_t> line(data + 2 + nl + 1, size - 2 - nl - 1);
    Decoder d(tpl, e);
    std::vector<uint8_t> buf(max_length(tpl, e));
    uint64_t seen = 0;
    for (size_t i = 0; i < line.size(); i += chunk)
        d.feed(line.subspan(i, std::min(chunk, line.size() - i)), [&](const Frame& f) {
            ++seen;
            for (double a : f.axis) FUZZ_CHECK(std::isfinite(a) && a >= e.scale.lo_deg && a <= e.scale.hi_deg);
            if (e.format == Format::Decimal) return;
            const size_t n = encode(tpl, e, f, buf);
            FUZZ_CHECK(n <= buf.size());
            Decoder again(tpl, e);
            int frames = 0;
            again.feed(std::span<const uint8_t>(buf.data(), n), [&](const Frame& g) {
                ++frames;
                FUZZ_CHECK(same(f, g));
            });
            FUZZ_CHECK(frames == 1);
        });
    FUZZ_CHECK(d.frames() == seen);
    return 0;
}

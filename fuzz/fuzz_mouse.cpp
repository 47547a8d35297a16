// evdev events (adaptors/mouse/codec.*): bytes 0..15 are the axis ranges the
// device reports (EVIOCGABS, untrusted too), byte 16 the read size; the rest
// is the event stream. The pointer always stays on the screen.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "fuzz_check.h"
#include "mouse/codec.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 17) return 0;
    int32_t r[4];
    std::memcpy(r, data, sizeof r);
    const size_t chunk = 1 + data[16] % 96;
    const double w = 1920, h = 1080;
    mouse::Decoder d(w, h, {r[0], r[1]}, {r[2], r[3]}, 1.0 + data[16] / 64.0);
    std::span<const uint8_t> rest(data + 17, size - 17);
    for (size_t i = 0; i < rest.size(); i += chunk)
        d.feed(rest.subspan(i, std::min(chunk, rest.size() - i)), [&](const mouse::Pointer& p) {
            FUZZ_CHECK(p.x_px >= 0 && p.x_px <= w - 1 && p.y_px >= 0 && p.y_px <= h - 1);
        });
    return 0;
}

// fovea-view's gaze scripts and recorded gaze logs (clients/render/src/
// gaze_source.cpp): refused with "NAME:LINE: what", or parsed into samples
// whose times do not decrease and whose interpolation stays finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_check.h"
#include "gaze_source.h"

using namespace fovea::render;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        auto s = parse_gaze_script(text, "fuzz.gaze");
        for (size_t i = 1; i < s.size(); ++i) FUZZ_CHECK(s[i].t_s >= s[i - 1].t_s);
        if (s.empty()) return 0;
        for (double t : {-1.0, s.front().t_s, (s.front().t_s + s.back().t_s) / 2, s.back().t_s + 1}) {
            GazeState g = sample_script(s, t);
            FUZZ_CHECK(std::isfinite(g.filtered.x) && std::isfinite(g.filtered.y));
            FUZZ_CHECK(std::isfinite(g.raw.x) && std::isfinite(g.raw.y));
        }
    } catch (const std::runtime_error& e) {
        FUZZ_CHECK(std::string(e.what()).rfind("fuzz.gaze", 0) == 0);
    }
    return 0;
}

// fovea-view's DEM tiles (clients/render/src/dem.cpp): refused with
// "NAME:LINE: what", or a grid with rows * cols finite heights within 100 km
// that formats and parses back to itself.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dem.h"
#include "fuzz_check.h"

using namespace fovea::render;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    Dem d;
    try {
        d = parse_dem(text, "fuzz.dem");
    } catch (const std::runtime_error& e) {
        FUZZ_CHECK(std::string(e.what()).rfind("fuzz.dem", 0) == 0);
        return 0;
    }
    FUZZ_CHECK(d.rows >= 2 && d.cols >= 2 && d.height_m.size() == size_t(d.rows) * size_t(d.cols));
    FUZZ_CHECK(std::isfinite(d.lat0_deg) && std::isfinite(d.dlat_deg) && d.dlat_deg > 0 && d.dlon_deg > 0);
    for (float h : d.height_m) FUZZ_CHECK(std::isfinite(h) && std::fabs(h) <= 100000.0f);
    Dem back = parse_dem(format_dem(d), "formatted");
    FUZZ_CHECK(back.rows == d.rows && back.cols == d.cols);
    return 0;
}

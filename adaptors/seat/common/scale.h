// Degrees <-> integers on the wire, shared by every seat codec (and their
// emulators): a linear map of [lo_deg, hi_deg] onto [0, 2^bits - 1]
// (SimTools/FlyPT) or counts = deg * per_deg + offset (Modbus, CiA 402).
// Pure; clamps before encoding so a value never wraps on the wire.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace fovea::seat {

struct RangeScale {
    double lo_deg = -60, hi_deg = 60;
    int bits = 16;
    uint32_t max_code() const { return bits >= 32 ? 0xFFFFFFFFu : (1u << bits) - 1u; }
    uint32_t encode(double deg) const {
        double u = (std::clamp(deg, lo_deg, hi_deg) - lo_deg) / (hi_deg - lo_deg);
        return uint32_t(std::lround(u * max_code()));
    }
    double decode(uint32_t code) const {
        return lo_deg + (hi_deg - lo_deg) * double(std::min(code, max_code())) / max_code();
    }
};

// The smallest |counts per degree| a configuration may give: one count is
// at most 1000 deg, so any 32-bit count (and its rate over 0.1 ms) decodes to
// degrees a seat.state float holds (a denormal per_deg made every count inf).
constexpr double kMinCountsPerDeg = 1e-3;
inline bool counts_per_deg_ok(double per_deg) { return std::fabs(per_deg) >= kMinCountsPerDeg; }

struct LinearScale {
    double per_deg = 100; // counts per degree
    double offset = 0;    // counts at 0 deg
    int64_t lo = -32768, hi = 32767; // what the register or object holds
    int64_t encode(double deg) const {
        return std::clamp<int64_t>(std::llround(deg * per_deg + offset), lo, hi);
    }
    double decode(int64_t counts) const { return (double(counts) - offset) / per_deg; }
};

} // namespace fovea::seat

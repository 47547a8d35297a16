// Percentile summaries for benchmark output (median and p99, never maxima).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

namespace fovea::bench {

inline double percentile(std::vector<double>& v, double p) {
    if (v.empty()) return NAN;
    size_t k = std::min(v.size() - 1, size_t(std::floor(p / 100.0 * double(v.size() - 1) + 0.5)));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

inline nlohmann::json summary_us(std::vector<double> us) {
    auto r = [](double x) { return std::round(x * 100) / 100; };
    return {{"n", us.size()},
            {"p50_us", r(percentile(us, 50))},
            {"p90_us", r(percentile(us, 90))},
            {"p99_us", r(percentile(us, 99))}};
}

} // namespace fovea::bench

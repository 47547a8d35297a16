#include "probe_rate.h"

#include <algorithm>

namespace fovea::sim {

Rate streaming_rate(const std::vector<int64_t>& t, bool device, double claimed_hz) {
    Rate r;
    r.clock = device ? "device" : "host";
    if (t.size() < 2) return r;
    const int64_t outage = std::max<int64_t>(100'000'000, claimed_hz > 0 ? int64_t(10e9 / claimed_hz) : 0);
    const int64_t at_once = claimed_hz > 0 ? int64_t(0.25e9 / claimed_hz) : 1'000'000; // read as a backlog
    std::vector<int64_t> d(t.size() - 1), normal;
    for (size_t i = 1; i < t.size(); ++i) d[i - 1] = t[i] - t[i - 1];
    for (int64_t x : d)
        if (x >= at_once && x <= outage) normal.push_back(x);
    int64_t typical = 0;
    if (!normal.empty()) {
        std::nth_element(normal.begin(), normal.begin() + long(normal.size() / 2), normal.end());
        typical = normal[normal.size() / 2];
    }
    int64_t out_ns = 0;
    for (size_t i = 0; i < d.size(); ++i) {
        if (d[i] >= 0 && d[i] <= outage) continue;
        // The interval would have held one period anyway; on the host clock
        // also credit the backlog read right after it.
        size_t k = 0;
        while (!device && i + 1 + k < d.size() && d[i + 1 + k] >= 0 && d[i + 1 + k] < at_once) ++k;
        int64_t silent = std::max<int64_t>(0, d[i] - int64_t(k + 1) * typical);
        if (d[i] >= 0 && silent <= outage) continue; // the device streamed through it
        ++r.outages;
        r.outage_s += double(silent) * 1e-9;
        out_ns += d[i] >= 0 ? silent : 0;
    }
    int64_t span = 0;
    size_t intervals = 0; // a device clock going back spans no known time
    for (int64_t x : d)
        if (x >= 0) span += x, ++intervals;
    span -= out_ns;
    r.hz = span > 0 ? double(intervals) * 1e9 / double(span) : 0;
    return r;
}

} // namespace fovea::sim

// How a reader's paced waits ended (fovea_wait_paced_stats), as bench JSON:
// the learnt period and margin in µs, and each ending's share of the waits.
#pragma once

#include <algorithm>

#include <nlohmann/json.hpp>

#include "fovea/fovea.h"

namespace fovea::bench {

inline nlohmann::json paced_json(const fovea_wait_stats& st) {
    const double waits = double(std::max<uint64_t>(st.waits, 1));
    return {{"period_us", double(st.period_ns) * 1e-3}, {"margin_us", double(st.margin_ns) * 1e-3},
            {"caught", double(st.caught) / waits},     {"overslept", double(st.overslept) / waits},
            {"ready", double(st.ready) / waits},       {"futex", double(st.futex) / waits}};
}

} // namespace fovea::bench

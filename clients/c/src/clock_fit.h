// Clock-sync arithmetic (pure, no sockets): one exchange's offset and bound,
// the choice of a run's best exchange, and the drift fit over runs.
#pragma once

#include <cstdint>
#include <deque>

#include "fovea/fovea.h"

namespace fovea::client {

struct Exchange {
    int64_t t0, t1, t2, t3; // client send, daemon receive, daemon send, client receive
};

// A run's result: offset (daemon - local) at daemon time ref, true within +-bound.
struct ClockPoint {
    int64_t ref_daemon_ns = 0;
    int64_t offset_ns = 0;
    int64_t bound_ns = 0;
    int64_t rtt_ns = 0;
};

// The exchange as a ClockPoint: offset ((t1 - t0) + (t2 - t3)) / 2 at the
// daemon's midpoint, bound half the round trip widened for clock rates that
// differ by up to FOVEA_CLOCK_DRIFT_MAX_PPM. False for an impossible exchange
// (negative round trip or daemon time: a clock that stepped back).
bool exchange_point(const Exchange& e, ClockPoint* out);

// The estimate of a history of runs (newest last): offset and uncertainty of
// the newest run; drift by a line fit weighted 1/bound², with its worst-case
// bound sum(w |t - t̄| bound) / sum(w (t - t̄)²), once the runs span 100 ms.
void fit_estimate(const std::deque<ClockPoint>& runs, uint32_t answered, fovea_clock_estimate* out);

} // namespace fovea::client

// The probe's rate estimate from a stream's record stamps: the rate while
// the device streamed, with its outages counted apart.
#pragma once

#include <cstdint>
#include <vector>

namespace fovea::sim {

// The rate while the device streamed. Time in which the device sent nothing
// (an unplug, or a host stall that froze it) is an outage, reported apart:
// it is not a slow rate. An interval over max(100 ms, 10 claimed periods),
// or a device clock going back, holds one. Device time where the device
// stamps its records: it shows the device's own pacing, not the host's
// reads. On the host clock a long interval can also be our reader stalling
// while the kernel kept the bytes: the backlog then arrives at once, and the
// device streamed for as long as that backlog took at the normal interval;
// only the rest of the gap is an outage.
struct Rate {
    double hz = 0;       // records per second while streaming
    int outages = 0;     // gaps in which the device sent nothing
    double outage_s = 0; // their total
    const char* clock = "host";
};

// t: one stream's stamps in order (ns); device_clock: they are the device's
// own; claimed_hz: the rate the device claims (0 = unknown).
Rate streaming_rate(const std::vector<int64_t>& t, bool device_clock, double claimed_hz);

} // namespace fovea::sim

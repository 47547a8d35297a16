// The device-thread half of a seat: one shaped setpoint per device tick from
// the intents the main thread queued in its SeatLink, and the daemon's flags
// and setpoint laid over the device's own seat.state records. DeviceRunner
// owns one per seat and delegates to it; no allocation or locking per tick.
#pragma once

#include <cmath>
#include <cstdint>

#include "adaptor.h"
#include "fovea_seat.h"
#include "seat_link.h"
#include "seat_shaper.h"

namespace fovea {

class SeatTicker {
public:
    SeatTicker(SeatLink& link, uint32_t axis_count) : link_(link), shaper_(link.cfg), axis_count_(axis_count) {}

    // The driver drains next_command() until it answers false each cycle:
    // a setpoint, then false, then the next tick's setpoint.
    bool next(DeviceCommand& c);
    // The daemon's flags and setpoint on a seat.state record from the device.
    void overlay(fovea_seat_state& st);
    // A reconnected seat: start again from its measured attitude.
    void restart();

private:
    SeatLink& link_;
    SeatShaper shaper_;
    const uint32_t axis_count_;
    bool emitted_ = false;      // a setpoint went out since the driver last heard "no more"
    bool started_ = false;      // the shaper starts from the first measured attitude
    int64_t last_ns_ = 0, wait_since_ns_ = 0;
    uint64_t epoch_ = 0, latest_seen_ = 0;
    double measured_[2] = {NAN, NAN};
};

} // namespace fovea

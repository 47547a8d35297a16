// What the main thread (lease, envelope checks, watchdog) and a seat's device
// thread (the shaper) share: a lock-free intent queue, a neutral epoch that
// no full queue can lose, the daemon-owned state flags, and the shaper's
// newest setpoint for planning and shutdown.
#pragma once

#include <atomic>
#include <cstdint>

#include "../spsc_queue.h"
#include "foundation/seqlock_slot.h"
#include "fovea_seat.h"
#include "seat_config.h"
#include "seat_shaper.h"

namespace fovea {

struct SeatLink {
    SeatLink(SeatConfig c, SeatAxes a) : cfg(std::move(c)), axes(a) {}
    const SeatConfig cfg;
    const SeatAxes axes;   // where pitch and roll sit in the device's axis list
    uint32_t output = 0;   // index of its "seat.state" output

    // main -> device
    SpscQueue<SeatIntent, 64> intents; // SeatIntent::epoch: the neutral epoch it was queued in
    // Streamed targets and cues supersede each other: the newest waits in a
    // seqlocked slot instead of the queue, so a client streaming faster than
    // the device's rate never fills the queue. Applied in seq order with the
    // queued intents.
    void put_latest(const SeatIntent& in) { latest_.store(in); } // main thread
    // Device thread: the newest streamed intent if it changed since seen.
    bool take_latest(SeatIntent& out, uint64_t& seen) const {
        for (int tries = 0; tries < 4; ++tries)
            if (latest_.load_if_new(out, seen)) return true;
        return false; // unchanged, or being written: next tick
    }
    // Watchdog, vanished controller, shutdown: bumping the epoch sends the
    // seat to neutral and voids every intent queued before it.
    std::atomic<uint64_t> neutral_epoch{0};
    std::atomic<uint64_t> neutral_seq{0}; // the command number that neutral reports
    std::atomic<uint32_t> daemon_flags{0}; // FOVEA_SEAT_CONTROLLED | WATCHDOG | LIMIT

    // device -> main
    std::atomic<double> setpoint[2] = {0.0, 0.0};
    std::atomic<bool> at_neutral{true};
    std::atomic<bool> shaping{false}; // the device takes setpoints (streaming, shaper started)

private:
    SeqlockSlot<SeatIntent> latest_;
};

} // namespace fovea

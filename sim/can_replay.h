// `fovea-sim regress` for CAN logs (candump format, candump_log.h): plays
// the drives' side of a recorded CANopen session on a Unix test bus, so the
// seat driver cannot tell it from the emulator. Like the byte replayer
// (replay.h): the host's frames are synchronisation points (replay waits
// until the host has sent that many, then re-anchors its clock there) and
// the devices' frames keep their logged spacing. The host's own heartbeat
// (0x700 + its node) is periodic, not an answer, and is not counted. A log
// without T/R directions (a plain `candump -l` capture) is split by COB-ID:
// NMT, SYNC, RPDOs, SDO requests and the host heartbeat are the host's.
// A logged "close" event ends the replay: what follows is the host's close.
// The adaptor is stopped two host cycles after the last logged device frame
// (delivered()), so it has read them and no silence timeout has run.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "canopen/can_bus.h"
#include "canopen/candump_log.h"

namespace fovea::sim {

class CanReplayer {
public:
    // bus: "unix:PATH" to listen on; host_node: the host's heartbeat node id;
    // cycle_frames: what the host sends per tick besides its heartbeat (CSP:
    // two RPDOs and a SYNC; PP: two RPDOs).
    CanReplayer(const std::string& log, std::string bus, int host_node, int cycle_frames, int sync_timeout_ms = 1500);
    const LogHeader& header() const { return log_.header; }
    void start(); // listens; throws std::runtime_error
    void run(const std::atomic<bool>& stop);
    // Every logged device frame before the close was sent.
    bool delivered() const { return delivered_.load(); }
    // The log's last TPDO is being sent: the host's next seat.state is the
    // recording's last. Device frames after it (before the close) are not sent.
    bool last_sent() const { return last_sent_.load(); }
    bool finished() const { return finished_.load(); }

private:
    bool host_frame(const seat_canopen::CandumpEntry& e) const;
    void drain(int timeout_ms);

    seat_canopen::CandumpLog log_;
    std::string bus_;
    int host_node_;
    int cycle_frames_;
    int sync_timeout_ms_;
    bool directed_ = false; // the log says T/R
    std::unique_ptr<seat_canopen::UnixCanListener> listen_;
    std::unique_ptr<seat_canopen::CanBus> host_;
    uint64_t host_frames_ = 0;
    std::atomic<bool> delivered_{false}, finished_{false}, last_sent_{false};
    size_t last_tpdo_ = SIZE_MAX; // index of the last device TPDO before the close
};

} // namespace fovea::sim

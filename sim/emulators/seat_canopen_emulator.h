// A CANopen seat: two CiA 402 drives (node = pitch, node + 1 = roll) over
// the pneumatic model, on the Unix test bus (can_bus.h; this kernel has no
// SocketCAN). Each drive has a small object dictionary (the objects the
// seat uses; others abort 0x06020000), NMT, expedited SDO, RPDO1/TPDO1 as
// mapped by the host (other mappings abort 0x06040041), SYNC, producer
// heartbeat, heartbeat consumer (the host silent past 0x1016:01 -> EMCY
// 0x8130, the seat goes neutral, then Fault) and EMCY for drive faults.
// Statusword bit 14 = e-stop, bit 15 = homed (manufacturer-specific).
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "canopen/can_bus.h"
#include "canopen/codec.h"
#include "seat_emulator.h"

namespace fovea::sim {

struct SeatCanopenEmuOptions {
    SeatEmuOptions seat;
    std::string bus;              // unix:PATH
    int node = 1;                 // pitch drive; roll = node + 1
    double counts_per_deg = 1000; // position units
};

class SeatCanopenEmulator {
public:
    explicit SeatCanopenEmulator(const SeatCanopenEmuOptions& o);
    ~SeatCanopenEmulator();
    void start();                 // listens on the bus; throws std::runtime_error
    void run(const std::atomic<bool>& stop);
    uint64_t requests() const { return dev_.requests(); }
    uint64_t frames_in() const { return frames_in_; }
    // Every frame the host sent, in order (tests check the sequence).
    std::vector<seat_canopen::CanFrame> host_frames() const { return log_; }

private:
    struct Node {
        uint8_t id = 0;
        seat_canopen::NmtState nmt = seat_canopen::kPreOperational;
        seat_canopen::State402 state = seat_canopen::State402::SwitchOnDisabled;
        std::map<uint32_t, uint32_t> od;  // (index << 8 | sub) -> value
        uint16_t cw = 0, last_cw = 0;
        int32_t rpdo_target = 0;
        bool ack = false;                  // PP set-point acknowledge
        int64_t last_heartbeat_sent = 0, last_event = 0;
        bool fault_reported = false;
    };
    void frame(const seat_canopen::CanFrame& f, int64_t now);
    void sdo(Node& n, const seat_canopen::Sdo& s, int64_t now);
    void controlword(Node& n, int axis, uint16_t cw);
    void on_sync(int64_t now);
    void periodic(int64_t now);
    void send(const seat_canopen::CanFrame& f);
    void send_tpdo(Node& n, int axis);
    uint16_t statusword(const Node& n, int axis) const;
    void fault(Node& n, uint16_t code);
    uint32_t od(const Node& n, uint16_t index, uint8_t sub) const;

    SeatCanopenEmuOptions o_;
    SeatDevice dev_;
    std::unique_ptr<seat_canopen::UnixCanListener> listen_;
    std::unique_ptr<seat_canopen::CanBus> host_;
    Node nodes_[2];
    int64_t last_host_hb_ = 0;
    bool host_hb_seen_ = false, watchdog_fired_ = false;
    uint64_t frames_in_ = 0;
    std::vector<seat_canopen::CanFrame> log_;
    std::vector<std::pair<int64_t, seat_canopen::CanFrame>> late_; // late replies (due, frame)
};

} // namespace fovea::sim

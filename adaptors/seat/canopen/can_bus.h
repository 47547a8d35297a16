// The CAN bus seam. The seat's CANopen driver and emulator talk through a
// CanBus; which one is configuration (`bus = "..."`):
//   "socketcan:IFACE"  a CAN_RAW socket on a SocketCAN interface (can0, vcan0)
//                      - real use; needs a kernel with CAN (this VM has none)
//   "unix:PATH"        struct can_frame per packet on a Unix SOCK_SEQPACKET
//                      socket: a two-party bus between processes for tests
//                      and `fovea-sim seat --transport canopen`; the emulator
//                      listens (UnixCanListener), the driver connects.
// Both carry the kernel's struct can_frame (16 bytes), so the bytes a test
// bus sees are the bytes SocketCAN would carry. CanBus::pair() is an
// in-process bus (socketpair) for unit tests.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "canopen/codec.h"

namespace fovea::seat_canopen {

class CandumpWriter;

class CanBus {
public:
    explicit CanBus(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
    virtual ~CanBus();
    CanBus(const CanBus&) = delete;
    CanBus& operator=(const CanBus&) = delete;
    // Throws DeviceError when the bus is gone; false if the frame could not
    // be queued (a full transmit queue drops it, as a CAN controller would).
    bool send(const CanFrame& f);
    // One frame within timeout_ms (false on timeout); *t_ns = CLOCK_MONOTONIC
    // at read. Throws DeviceError on hang-up or error.
    bool recv(CanFrame& f, int timeout_ms, int64_t* t_ns);
    const std::string& describe() const { return name_; }
    int fd() const { return fd_; }
    // Every frame sent and received from now on goes to this candump log
    // (candump_log.h); nullptr stops. Not owned.
    void set_log(CandumpWriter* log) { log_ = log; }
    // Two connected in-process ends.
    static std::pair<std::unique_ptr<CanBus>, std::unique_ptr<CanBus>> pair();

private:
    int fd_;
    std::string name_;
    CandumpWriter* log_ = nullptr;
};

// "socketcan:IFACE" or "unix:PATH"; throws DeviceError naming the bus.
std::unique_ptr<CanBus> open_can_bus(const std::string& spec);
// True if spec names a bus kind this build knows (for config checks).
bool valid_bus_spec(const std::string& spec, std::string* why);

// The listening end of a "unix:PATH" bus (the emulator's).
class UnixCanListener {
public:
    explicit UnixCanListener(const std::string& spec); // throws std::runtime_error
    ~UnixCanListener();
    UnixCanListener(const UnixCanListener&) = delete;
    UnixCanListener& operator=(const UnixCanListener&) = delete;
    // A connecting host within timeout_ms, or nullptr.
    std::unique_ptr<CanBus> accept(int timeout_ms);
    int fd() const { return fd_; }

private:
    std::string path_;
    int fd_ = -1;
};

} // namespace fovea::seat_canopen

// The seats' main-thread half: one controlling connection per seat (the
// lease: acquire/release, tied to the connection, operators only), the
// envelope check of every client command, the watchdog that sends the seat
// to neutral when its controller falls silent or vanishes, and the
// neutral-before-exit of a stopping daemon. Motion itself is shaped on the
// device's thread (seat_shaper.h); this side only queues intents.
#pragma once

#include <cstdint>
#include <map>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../access.h"
#include "../event_loop.h"
#include "fovea_seat.h"

namespace fovea {

class DeviceRunner;
struct SeatLink;

class SeatService {
public:
    explicit SeatService(EventLoop& loop) : loop_(loop) {}
    ~SeatService() { devices_replaced(); }

    // A command for a seat, already past the role check, the device lookup
    // and the streaming check. r: the blank reply to fill.
    fovea_command_reply execute(const fovea_command& c, DeviceRunner& dev, const Peer& peer, uint64_t session,
                                fovea_command_reply r);
    void session_closed(uint64_t session);
    void devices_replaced(); // a reload replaced the runners: leases end
    // Every seat to neutral (no lease survives); then waits, at most each
    // seat's exit_timeout_s, until they rest there. Main thread; blocks,
    // calling keep_alive every few ms (the heartbeat and the systemd watchdog
    // must not stop while a seat takes seconds to get back).
    void all_to_neutral(const std::vector<std::unique_ptr<DeviceRunner>>& devices, const char* why,
                        const std::function<void()>& keep_alive = {});
    // Lease and envelope of a seat for status.
    nlohmann::json describe(const DeviceRunner& dev) const;

private:
    struct Slot {
        DeviceRunner* dev = nullptr;
        uint64_t owner = 0; // session, 0 = free
        std::string who;
        int timer_fd = -1;
        uint64_t watchdog_trips = 0;
    };
    Slot& slot(DeviceRunner& dev);
    void feed(Slot& s);
    void end_lease(Slot& s, bool watchdog, const char* why);
    bool push(DeviceRunner& dev, SeatLink& link, uint32_t kind, const double* v, double duration, uint64_t seq);

    EventLoop& loop_;
    std::map<std::string, Slot, std::less<>> slots_;
};

const char* seat_op_name(uint32_t op);

} // namespace fovea

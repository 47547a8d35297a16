// A serial (RS-232) seat on a pty: decodes the host's SimTools/FlyPT output
// string with the seat_serial codec, drives the pneumatic model, and sends
// the feedback string (if configured) once per tick. The start string
// enables the seat, the stop string parks it at neutral.
#pragma once

#include <atomic>
#include <string>

#include "pty.h"
#include "seat_emulator.h"
#include "serial/codec.h"

namespace fovea::sim {

struct SeatSerialEmuOptions {
    SeatEmuOptions seat;
    std::string link;
    std::string output = "<255><255>F1<Axis1a>2<Axis2a>!", start = "<255><255>S", stop = "<255><255>E";
    std::string feedback; // "" = the seat sends nothing back
    seat_serial::Encoding enc;
};

class SeatSerialEmulator {
public:
    explicit SeatSerialEmulator(const SeatSerialEmuOptions& o); // throws on a bad template
    void start() { pty_.open(); }
    const std::string& path() const { return pty_.path(); }
    void run(const std::atomic<bool>& stop);
    // Safe from any thread: mirrored by the emulator thread after each read.
    uint64_t frames_received() const { return frames_.load(std::memory_order_relaxed); }
    uint64_t requests() const { return dev_.requests(); }
    uint64_t bad_bytes() const { return bad_.load(std::memory_order_relaxed); }
    const SeatModelState& state() { return dev_.model().state(); }

private:
    void send_feedback(int64_t now);
    SeatSerialEmuOptions o_;
    SeatDevice dev_;
    Pty pty_;
    std::vector<seat_serial::Token> fb_;
    seat_serial::Decoder out_, start_, stop_;
    std::vector<std::pair<int64_t, std::vector<uint8_t>>> queue_; // late replies: (due, bytes)
    bool garbage_sent_ = false;
    std::atomic<uint64_t> frames_{0}, bad_{0}; // out_'s counts, for other threads
};

} // namespace fovea::sim

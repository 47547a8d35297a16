// What every seat emulator shares (`fovea-sim seat --transport ...`): the
// pneumatic model (seat_model.h) on the device's clock, the fault schedule
// and the ground truth. The transports (seat_serial_emulator,
// seat_modbus_emulator, seat_canopen_emulator) only move bytes and call in.
//
// Truth: one JSON object per model tick, CLOCK_MONOTONIC t_ns:
//   {"t_ns":..,"pitch_deg":..,"roll_deg":..,"pitch_rate_dps":..,"roll_rate_dps":..,
//    "target_pitch_deg":..,"target_roll_deg":..,"flags":..,"fault_code":..,
//    "comm_loss":false,"device_watchdog":false,"requests":N}
// (flags = FOVEA_SEAT_* as the device reports them; requests = host
// commands the device has taken so far).
#pragma once

#include <atomic>

#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "seat_model.h"

namespace fovea::sim {

struct SeatFaults {
    double stall_at_s = -1;      // the cylinders stick at this time ...
    int stall_ms = 0;            // ... for this long (0 = for good)
    double comm_loss_at_s = -1;  // the device neither reads nor answers from this time ...
    int comm_loss_ms = 500;      // ... for this long
    double estop_at_s = -1;      // e-stop pressed at this time ...
    int estop_ms = 0;            // ... and released after this long (0 = for good)
    double fault_at_s = -1;      // drive fault with fault_code (for good)
    uint32_t fault_code = 0x7310; // CiA 402-style "speed/position" error by default
    int reply_delay_ms = 0;      // every answer this late
    int drop_every = 0;          // no answer to every Nth request / feedback frame
    double garbage_every_s = 0;  // an answer replaced by garbage this often
    int garbage_start = 0;       // random bytes before the first answer (serial, RTU)
    int device_watchdog_ms = 0;  // serial/canopen: no host frame this long -> neutral (0 = off;
                                 // Modbus: the comm-timeout register sets it)
};

struct SeatEmuOptions {
    SeatModelParams model;
    SeatFaults faults;
    double rate_hz = 100;      // model ticks and (serial, canopen) feedback frames
    double duration_s = 0;     // 0 = until stopped
    std::string truth_path;
    uint64_t seed = 1;
};

// The model on the emulator's clock with the fault schedule applied.
class SeatDevice {
public:
    explicit SeatDevice(const SeatEmuOptions& o);
    ~SeatDevice();
    SeatDevice(const SeatDevice&) = delete;
    SeatDevice& operator=(const SeatDevice&) = delete;
    void begin(int64_t t0_ns);               // the device powers up
    // Advances the model to now and writes a truth line; true while running.
    bool tick(int64_t now_ns);
    void host_frame(int64_t now_ns);         // a host command arrived (device watchdog, counts)
    bool comm_lost(int64_t now_ns) const;    // inside the comm-loss window
    bool drop_this();                        // drop_every: this answer is not sent
    bool garbage_now(int64_t now_ns);        // garbage_every: replace this answer
    void set_device_watchdog_ms(int ms) { watchdog_ms_ = ms; }
    SeatModel& model() { return m_; }
    const SeatModel& model() const { return m_; }
    const SeatEmuOptions& options() const { return o_; }
    std::mt19937_64& rng() { return rng_; }
    uint64_t requests() const { return requests_.load(std::memory_order_relaxed); } // any thread
    double seconds(int64_t now_ns) const { return double(now_ns - t0_) * 1e-9; }

private:
    SeatEmuOptions o_;
    SeatModel m_;
    std::mt19937_64 rng_;
    std::FILE* truth_ = nullptr;
    int64_t t0_ = 0, last_ = 0, last_host_ = 0, last_garbage_ = 0;
    int watchdog_ms_ = 0;
    std::atomic<uint64_t> requests_{0}; // read by tests while the emulator runs
    uint64_t answers_ = 0;
};

} // namespace fovea::sim

// Base of the serial-device emulators: owns a pty (with a stable link),
// runs the device's clock, paces every byte at the configured baud (10 bits
// per byte, 8N1, one byte at a time as a UART sends), answers host bytes,
// and applies the fault flags.
#pragma once

#include <atomic>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "faults.h"
#include "pty.h"
#include "truth.h"

namespace fovea::sim {

struct SerialEmuOptions {
    std::string link;        // symlink to the slave ("" = print the slave path only)
    int baud = 115200;
    double rate_hz = 120;
    double duration_s = 0;   // 0 = until stopped
    std::string truth_path;  // ground truth JSONL ("" = link + ".truth.jsonl" if link set)
    uint64_t seed = 1;
    double noise = 0;        // device noise (units per device: px, inches)
    double latency_ms = 0;   // device-internal latency: record shows the truth this long ago
    Faults faults;
};

class SerialEmulator {
public:
    explicit SerialEmulator(const SerialEmuOptions& o);
    virtual ~SerialEmulator() = default;
    // Creates the pty; path() is valid afterwards.
    void start();
    const std::string& path() const { return pty_.path(); }
    // Runs until stop, or duration_s has passed.
    void run(const std::atomic<bool>& stop);
    uint64_t records_sent() const { return records_; }

protected:
    virtual void on_host(std::span<const uint8_t> bytes, int64_t t_model_ns) = 0;
    virtual void tick(int64_t t_model_ns) = 0; // once per device period
    virtual void on_reconnect() {}             // the device power-cycled
    // A data record: faults (drop/garbage/wrong baud) apply; false if hung up.
    bool send_record(std::vector<uint8_t> bytes);
    // A command answer: paced and garbled at the wrong baud, never dropped.
    bool send_reply(std::vector<uint8_t> bytes);
    int64_t now_model() const;
    // CLOCK_MONOTONIC when the first byte of the last write was complete on
    // the line (the host's UART could hand it over): the truth's t_first_ns.
    int64_t last_first_byte_ns() const { return last_first_byte_ns_; }
    SerialEmuOptions o_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> gauss_{0.0, 1.0};
    TruthWriter truth_;

private:
    bool paced_write(std::vector<uint8_t>& b);
    Pty pty_;
    int64_t record_due_ = 0; // CLOCK_MONOTONIC the current tick was due (0 outside tick)
    int64_t t0_ = 0, wire_free_ = 0, last_garbage_ = 0, last_first_byte_ns_ = 0;
    uint64_t records_ = 0;
    bool garbage_sent_ = false;
};

} // namespace fovea::sim

// SMI iView X emulator: binds the command port (4444), answers ET_PNG,
// takes ET_FRM / ET_STR [rate] / ET_EST, streams ET_SPL lines to the data
// port (5555) of the host that spoke last, and plays the calibration and
// validation dialogue (ET_CAL -> ET_CSZ, ET_PNT..., ET_CHG..., ET_FIN;
// ET_VLS/ET_VLX). Samples come from the observer model with pixel noise.
#pragma once

#include <netinet/in.h>

#include <atomic>
#include <random>
#include <string>

#include "faults.h"
#include "observer.h"
#include "smi/codec.h"
#include "truth.h"

namespace fovea::sim {

struct SmiEmuOptions {
    std::string host = "127.0.0.1";
    uint16_t command_port = 4444, data_port = 5555;
    double rate_hz = 250;      // device rate (RED 250)
    double duration_s = 0;
    double noise_px = 0;
    double latency_ms = 0;
    std::string truth_path;
    uint64_t seed = 1;
    int cal_step_ms = 300;     // auto-accept interval per calibration point
    ObserverParams observer;
    Faults faults;             // garbage_every_s, drop_every, stall, disconnect
};

class SmiEmulator {
public:
    explicit SmiEmulator(const SmiEmuOptions& o);
    ~SmiEmulator();
    void start(); // binds; throws std::runtime_error
    void run(const std::atomic<bool>& stop);
    uint16_t command_port() const;
    uint64_t samples_sent() const { return sent_; }

private:
    void on_command(std::string_view line, const sockaddr_in& from, int64_t t);
    void send_line(const std::string& l);
    void cal_step(int64_t now);
    SmiEmuOptions o_;
    int fd_ = -1;
    sockaddr_in peer_{};
    bool have_peer_ = false, streaming_ = false;
    double out_rate_ = 0;
    smi::Format fmt_;
    Observer obs_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> gauss_{0.0, 1.0};
    TruthWriter truth_;
    uint64_t sent_ = 0, seq_ = 0;
    // Calibration dialogue.
    int cal_points_ = 0, cal_index_ = 0;
    int64_t cal_next_ = 0;
    bool cal_validation_ = false;
};

} // namespace fovea::sim

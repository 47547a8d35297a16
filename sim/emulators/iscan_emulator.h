// ISCAN emulator: streams 0x44 0x44 + the configured words, one record per
// video field, from the observer model; honours start/stop bytes.
#pragma once

#include <memory>

#include "observer.h"
#include "serial_emulator.h"

namespace fovea::sim {

struct IscanEmuOptions {
    SerialEmuOptions serial;
    std::vector<std::string> words{"por_h", "por_v", "pupil_d", "por_h2", "por_v2", "pupil_d2"};
    int start_byte = 0x80, stop_byte = 0x81; // -1: streams from power-up
    bool first_eye_left = false;
    ObserverParams observer;
};

class IscanEmulator final : public SerialEmulator {
public:
    explicit IscanEmulator(const IscanEmuOptions& o);
    // The value a word carries for an eye state (the emulator's quantisation).
    static int16_t word_value(const std::string& base, const EyeTruth& e, double noise_px);

private:
    void on_host(std::span<const uint8_t> bytes, int64_t t) override;
    void tick(int64_t t) override;
    void on_reconnect() override { streaming_ = io_.start_byte < 0; }
    IscanEmuOptions io_;
    Observer obs_;
    bool streaming_;
    uint64_t seq_ = 0;
};

} // namespace fovea::sim

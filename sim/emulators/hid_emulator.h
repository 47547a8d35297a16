// HID eye-tracker emulator behind the adaptor's transport seam (no /dev/uhid
// on this machine; where uhid exists the same reports would go through
// UHID_CREATE2/UHID_INPUT2). GazeHid-layout descriptor, Capabilities /
// Configuration / Status features, Control mode; Tracking Data reports at
// the device rate from the observer model once gaze output is enabled.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <random>

#include "faults.h"
#include "hid/codec.h"
#include "hid/hid_device.h"
#include "observer.h"
#include "truth.h"

namespace fovea::sim {

struct HidEmuOptions {
    double rate_hz = 90;
    ObserverParams observer;
    double noise_px = 0;
    std::string truth_path;
    uint64_t seed = 1;
    Faults faults; // stall_at/stall_ms, disconnect_at/reconnect_ms, garbage_every_s
    bool with_head = false;
};

// Shared state so the emulator can be re-opened after a "disconnect".
class HidEmulator {
public:
    explicit HidEmulator(const HidEmuOptions& o);
    // A new handle, as hid_open_path would give; throws DeviceError while
    // the device is unplugged.
    std::unique_ptr<hid::HidDevice> open();
    int mode() const { return mode_.load(); }
    const hid::Descriptor& descriptor() const { return desc_; }
    std::vector<uint8_t> descriptor_bytes() const { return bytes_; }
    // Next input report (blocks until due); empty if unplugged.
    std::vector<uint8_t> next_report(int timeout_ms, bool* gone);

private:
    friend class HidEmuHandle;
    HidEmuOptions o_;
    std::vector<uint8_t> bytes_;
    hid::Descriptor desc_;
    std::atomic<int> mode_{0};
    std::mutex m_;
    Observer obs_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> gauss_{0.0, 1.0};
    TruthWriter truth_;
    int64_t t0_ = 0, next_ = 0, last_garbage_ = 0;
    uint64_t seq_ = 0;
    bool disconnected_ = false;
};

} // namespace fovea::sim

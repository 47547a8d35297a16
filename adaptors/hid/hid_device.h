// The HID transport seam: what the HID eye-tracker adaptor needs from a
// device. The real implementation is hidraw through hidapi (hidraw_device.cpp);
// this machine has no /dev/uhid, so tests plug the emulator in here instead
// (sim/emulators/hid_emulator.h), behind the same interface.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace fovea::hid {

class HidDevice {
public:
    virtual ~HidDevice() = default;
    virtual std::vector<uint8_t> report_descriptor() = 0;
    // One input report (with its id byte when ids are used); 0 on timeout.
    // Throws DeviceError when the device is gone.
    virtual size_t read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) = 0;
    // Feature report id into buf (buf[0] = id on return); length, 0 if refused.
    virtual size_t get_feature(uint8_t id, std::span<uint8_t> buf) = 0;
    virtual bool set_feature(std::span<const uint8_t> report) = 0;
    virtual std::string describe() const = 0;
};

struct HidInfo {
    std::string path;
    uint16_t vid = 0, pid = 0;
    uint16_t usage_page = 0, usage = 0;
    std::string product;
};

// Devices whose top-level usage page is 0x12 (eye and head trackers).
std::vector<HidInfo> enumerate_trackers();
// Opens a hidraw node through hidapi; throws DeviceError.
std::unique_ptr<HidDevice> open_hidraw(const std::string& path);

} // namespace fovea::hid

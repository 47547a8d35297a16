// USB presence of a configured VID:PID, for hotplug: with libusb hotplug
// support a callback flips the state as the device comes and goes; without
// it, present() re-probes the bus at most once a second. Adaptors with a
// `usb = "VVVV:PPPP"` key fail open() while the device is absent and throw
// from run() when it leaves, so the daemon's retry brings them up and down
// without a restart.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

struct libusb_context;

namespace fovea {

// Parses "0403:6001" (hex); false if malformed.
bool parse_vid_pid(const std::string& s, uint16_t* vid, uint16_t* pid);

class UsbWatch {
public:
    UsbWatch(uint16_t vid, uint16_t pid);
    ~UsbWatch();
    UsbWatch(const UsbWatch&) = delete;
    UsbWatch& operator=(const UsbWatch&) = delete;
    bool present();
    bool hotplug() const { return hotplug_; } // event-driven (else polled)
    std::string describe() const;             // "USB 0403:6001 (hotplug)"
    const std::string& error() const { return error_; } // libusb unavailable

private:
    bool scan();
    uint16_t vid_, pid_;
    libusb_context* ctx_ = nullptr;
    bool hotplug_ = false;
    int handle_ = 0;
    std::atomic<bool> present_{false}, stop_{false};
    std::thread events_;
    int64_t last_scan_ = 0;
    bool last_result_ = false;
    std::string error_;
    friend int usb_watch_callback(libusb_context*, void*, int, void*);
};

} // namespace fovea

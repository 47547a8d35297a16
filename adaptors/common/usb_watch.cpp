#include "usb_watch.h"

#include <libusb.h>

#include <cstdio>

#include <fmt/format.h>

#include "foundation/clock.h"

namespace fovea {

bool parse_vid_pid(const std::string& s, uint16_t* vid, uint16_t* pid) {
    unsigned v = 0, p = 0;
    char tail = 0;
    if (s.size() != 9 || std::sscanf(s.c_str(), "%4x:%4x%c", &v, &p, &tail) != 2) return false;
    *vid = uint16_t(v), *pid = uint16_t(p);
    return true;
}

int usb_watch_callback(libusb_context*, void* /*device*/, int event, void* user) {
    auto* w = static_cast<UsbWatch*>(user);
    w->present_ = event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED;
    return 0;
}

namespace {
int hotplug_trampoline(libusb_context* c, libusb_device* d, libusb_hotplug_event e, void* u) {
    return usb_watch_callback(c, d, int(e), u);
}
} // namespace

UsbWatch::UsbWatch(uint16_t vid, uint16_t pid) : vid_(vid), pid_(pid) {
    int rc = libusb_init(&ctx_);
    if (rc != 0) {
        ctx_ = nullptr;
        error_ = fmt::format("libusb_init: {}", libusb_error_name(rc));
        return;
    }
    if (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
        rc = libusb_hotplug_register_callback(
            ctx_, libusb_hotplug_event(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
            LIBUSB_HOTPLUG_ENUMERATE, vid, pid, LIBUSB_HOTPLUG_MATCH_ANY, &hotplug_trampoline, this, &handle_);
        if (rc == LIBUSB_SUCCESS) {
            hotplug_ = true;
            events_ = std::thread([this] {
                while (!stop_.load()) {
                    timeval tv{0, 100000};
                    libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
                }
            });
        }
    }
}

UsbWatch::~UsbWatch() {
    stop_ = true;
    if (ctx_ && hotplug_) libusb_hotplug_deregister_callback(ctx_, handle_); // wakes the event thread
    if (events_.joinable()) events_.join();
    if (ctx_) libusb_exit(ctx_);
}

bool UsbWatch::scan() {
    libusb_device** list = nullptr;
    ssize_t n = libusb_get_device_list(ctx_, &list);
    bool found = false;
    for (ssize_t i = 0; i < n && !found; ++i) {
        libusb_device_descriptor d{};
        if (libusb_get_device_descriptor(list[i], &d) == 0) found = d.idVendor == vid_ && d.idProduct == pid_;
    }
    if (list) libusb_free_device_list(list, 1);
    return found;
}

bool UsbWatch::present() {
    if (!ctx_) return false;
    if (hotplug_) return present_.load();
    int64_t now = mono_ns();
    if (now - last_scan_ >= 1'000'000'000) { // periodic re-probe
        last_scan_ = now;
        last_result_ = scan();
    }
    return last_result_;
}

std::string UsbWatch::describe() const {
    return fmt::format("USB {:04x}:{:04x} ({})", vid_, pid_, !ctx_ ? error_ : hotplug_ ? "hotplug" : "polled");
}

} // namespace fovea

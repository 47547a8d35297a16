// Small helpers every device driver shares: config keys common to all
// drivers, the optional raw-traffic log and blank records.
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "adaptor.h"
#include "config_error.h"
#include "device_log.h"
#include "foundation/clock.h"
#include "serial_port.h"
#include "usb_watch.h"

namespace fovea {

// Reads an array of strings; ConfigError if it is not one.
inline std::vector<std::string> get_strings(const toml::table& t, const std::string& file,
                                            std::string_view key) {
    std::vector<std::string> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) config_fail(file, n, key, "expected an array of strings");
    for (const toml::node& e : *a) {
        auto s = e.value_exact<std::string>();
        if (!s) config_fail(file, &e, key, "expected an array of strings");
        out.push_back(*s);
    }
    return out;
}

// Serial settings from `baud` and `framing` keys.
inline SerialSettings get_serial(const toml::table& t, const std::string& f, int default_baud) {
    SerialSettings s;
    s.baud = get_or<int>(t, f, "baud", default_baud, 50, 4000000);
    if (!baud_supported(s.baud)) config_fail(f, t.get("baud"), "baud", "not a standard baud rate");
    std::string fr = get_or<std::string>(t, f, "framing", "8N1");
    if (!parse_framing(fr, s)) config_fail(f, t.get("framing"), "framing", "expected e.g. \"8N1\"");
    s.rtscts = get_or<bool>(t, f, "rtscts", false);
    return s;
}

// The optional raw device log (`log = "path"`), opened at each open().
inline std::unique_ptr<DeviceLogWriter> open_device_log(const std::string& path, const std::string& device,
                                                        const std::string& transport,
                                                        std::map<std::string, std::string> settings,
                                                        const std::string& config_inline, bool text) {
    if (path.empty()) return nullptr;
    LogHeader h;
    h.device = device;
    h.transport = transport;
    h.settings = std::move(settings);
    h.fields["Name"] = "fovead recording";
    if (!config_inline.empty()) h.fields["Fovea-Config"] = config_inline;
    h.mono_start_ns = mono_ns();
    try {
        return std::make_unique<DeviceLogWriter>(path, h, text);
    } catch (const std::exception& e) {
        throw DeviceError(e.what());
    }
}

// The optional `usb = "VVVV:PPPP"` key (hotplug gate); "" if absent.
inline std::string get_usb(const toml::table& t, const std::string& f) {
    std::string s = get_or<std::string>(t, f, "usb", "");
    uint16_t v, p;
    if (!s.empty() && !parse_vid_pid(s, &v, &p)) config_fail(f, t.get("usb"), "usb", "expected \"VVVV:PPPP\" in hex, e.g. \"0403:6001\"");
    return s;
}

// Holds the USB presence watch for an adaptor with a `usb` key.
class UsbGate {
public:
    explicit UsbGate(std::string vid_pid) : id_(std::move(vid_pid)) {}
    // open(): the device must be on the bus.
    void require() {
        if (id_.empty()) return;
        if (!w_) {
            uint16_t v = 0, p = 0;
            parse_vid_pid(id_, &v, &p);
            w_ = std::make_unique<UsbWatch>(v, p);
        }
        if (!w_->present()) throw DeviceError(w_->describe() + ": not present", ENODEV);
    }
    // run(): throws when the device has left the bus.
    void check() {
        if (w_ && !w_->present()) throw DeviceError(w_->describe() + ": unplugged", ENODEV);
    }

private:
    std::string id_;
    std::unique_ptr<UsbWatch> w_;
};

// A gaze sample with every float NaN and both eyes invalid.
inline fovea_gaze_sample blank_gaze(uint16_t device_id) {
    fovea_gaze_sample s{};
    s.h.type = FOVEA_REC_GAZE;
    s.h.size = sizeof s;
    s.h.device_id = device_id;
    s.h.t_device_ns = FOVEA_TIME_NONE;
    for (fovea_eye& e : s.eye) {
        e.x_norm = e.y_norm = e.x_px = e.y_px = e.pupil_mm = NAN;
        e.pos_mm[0] = e.pos_mm[1] = e.pos_mm[2] = NAN;
        e.distance_mm = e.raw[0] = e.raw[1] = NAN;
        e.valid = 0;
    }
    return s;
}

inline fovea_head_pose blank_pose(uint16_t device_id) {
    fovea_head_pose p{};
    p.h.type = FOVEA_REC_HEAD_POSE;
    p.h.size = sizeof p;
    p.h.device_id = device_id;
    p.h.t_device_ns = FOVEA_TIME_NONE;
    return p;
}

// Inline TOML of the [[device]] table, for the log header (replay config).
inline std::string inline_toml(const toml::table& table) {
    toml::table t = table;
    t.erase("log"); // the recording's own path is not part of the device's setup
    std::ostringstream ss;
    ss << toml::toml_formatter(t, toml::format_flags::none);
    std::string s = ss.str(), out = "{";
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    if (!s.empty() && s.front() == '{') return s; // already inline
    // toml_formatter writes "k = v" lines; join them into an inline table.
    size_t i = 0;
    bool first = true;
    while (i < s.size()) {
        size_t j = s.find('\n', i);
        if (j == std::string::npos) j = s.size();
        std::string line = s.substr(i, j - i);
        if (!line.empty()) {
            if (!first) out += ", ";
            out += line;
            first = false;
        }
        i = j + 1;
    }
    return out + "}";
}

} // namespace fovea

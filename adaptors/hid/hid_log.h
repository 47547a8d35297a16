// HID raw traffic in the device-log format (transport "hid"): the report
// descriptor and the feature reports the adaptor read go into the header
// (`# HID-Descriptor:`, `# HID-Feature-11:` ... as hex), each input report
// is a device->host entry, a lost device a `hangup` event. RecordingHid tees
// a live HidDevice into a log; LogHidDevice plays a log back behind the same
// seam, at the original timing (there is no uhid to replay into here).
#pragma once

#include <memory>
#include <string>

#include "device_log.h"
#include "hid_device.h"

namespace fovea::hid {

// The bytes of a hex header field (`# HID-Descriptor: 05010902…`, either
// case); throws std::runtime_error naming path:line and the field for an odd
// length or a character that is not a hex digit.
std::vector<uint8_t> header_bytes(const std::string& path, const LogHeader& h, const std::string& key);

class RecordingHid final : public HidDevice {
public:
    // The log lives in *slot (owned by the adaptor, so one file spans
    // re-plugs): created on first use with this session's descriptor and
    // features in the header; later sessions add a `reopen` event.
    RecordingHid(std::unique_ptr<HidDevice> inner, std::unique_ptr<DeviceLogWriter>* slot, const std::string& path,
                 const std::string& config_inline);
    std::vector<uint8_t> report_descriptor() override;
    size_t read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override;
    size_t get_feature(uint8_t id, std::span<uint8_t> buf) override;
    bool set_feature(std::span<const uint8_t> r) override;
    std::string describe() const override { return inner_->describe() + " (recorded)"; }

private:
    void ensure_log();
    std::unique_ptr<HidDevice> inner_;
    std::string path_, config_;
    LogHeader header_;
    std::unique_ptr<DeviceLogWriter>* slot_;
    bool reopened_ = false;
};

class LogHidDevice final : public HidDevice {
public:
    explicit LogHidDevice(const std::string& log_path); // throws std::runtime_error
    std::vector<uint8_t> report_descriptor() override { return descriptor_; }
    size_t read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override;
    size_t get_feature(uint8_t id, std::span<uint8_t> buf) override;
    bool set_feature(std::span<const uint8_t>) override { return true; }
    std::string describe() const override { return "hid log " + path_; }
    bool finished() const { return next_ >= entries_.size(); }
    const LogHeader& header() const { return header_; }

private:
    std::string path_;
    LogHeader header_;
    std::vector<uint8_t> descriptor_;
    std::vector<std::vector<uint8_t>> features_; // by report id
    std::vector<LogEntry> entries_;
    size_t next_ = 0;
    int64_t base_ = 0;
};

} // namespace fovea::hid

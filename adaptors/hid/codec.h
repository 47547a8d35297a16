// HID "Eye and Head Trackers" usage page 0x12 (HUTRR74; devices.md §4), pure
// codec, no I/O: a report-descriptor parser that locates fields by usage and
// parent collection (no hard-coded offsets), bit-level field access, and a
// descriptor builder in Microsoft's GazeHid layout for the emulator and tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fovea::hid {

constexpr uint16_t kPage = 0x12;
namespace usage {
constexpr uint16_t EyeTracker = 0x01, HeadTracker = 0x02, TrackingData = 0x10,
                   Capabilities = 0x11, Configuration = 0x12, Status = 0x13, Control = 0x14,
                   Timestamp = 0x20, PosX = 0x21, PosY = 0x22, PosZ = 0x23, GazePoint = 0x24,
                   LeftEye = 0x25, RightEye = 0x26, HeadPosition = 0x27, HeadDirection = 0x28,
                   RotX = 0x29, RotY = 0x2A, RotZ = 0x2B, Quality = 0x100, MinDistance = 0x101,
                   OptDistance = 0x102, MaxDistance = 0x103, MaxScreenWidth = 0x104,
                   MaxScreenHeight = 0x105, DisplayVendor = 0x200, DisplayProduct = 0x201,
                   DisplaySerial = 0x202, DisplayDate = 0x203, CalWidth = 0x204, CalHeight = 0x205,
                   SamplingFrequency = 0x300, ConfigStatus = 0x301, ModeRequest = 0x400;
}
namespace mode {
constexpr uint8_t GazePoint = 1, EyePosition = 2, HeadPosition = 4;
}

enum class Kind : uint8_t { Input = 0, Output = 1, Feature = 2 };

// One value in a report: report id, bit position and size, its usage and
// the usage of the collection that directly contains it.
struct Field {
    Kind kind = Kind::Input;
    uint8_t report_id = 0;
    uint32_t bit_offset = 0; // from the first byte after the report id
    uint8_t bit_size = 0;
    uint32_t usage = 0;      // (page << 16) | id
    uint32_t parent = 0;     // usage of the innermost enclosing collection
    int32_t logical_min = 0, logical_max = 0;
    bool constant = false;
    bool is_signed() const { return logical_min < 0; }
};

class Descriptor {
public:
    static constexpr size_t kMaxFields = 512;
    // Parses a report descriptor; false + *err on malformed or oversized input.
    bool parse(std::span<const uint8_t> bytes, std::string* err);
    const std::vector<Field>& fields() const { return fields_; }
    // The first field with this usage (and parent, if nonzero) of this kind.
    const Field* find(Kind k, uint32_t usage, uint32_t parent = 0) const;
    // All consecutive fields with this usage (a multi-byte value declared as
    // N x 8-bit, like GazeHid's timestamp), as a little-endian value.
    bool read_le(Kind k, uint32_t usage, std::span<const uint8_t> report, uint64_t* v) const;
    // Report length in bytes including the id byte (0 if unknown).
    size_t report_bytes(Kind k, uint8_t id) const;
    bool uses_report_ids() const { return uses_ids_; }
    uint32_t application() const { return application_; } // top-level usage

private:
    std::vector<Field> fields_;
    uint32_t bits_[3][256]{};
    bool uses_ids_ = false;
    uint32_t application_ = 0;
};

constexpr uint32_t U(uint16_t id) { return (uint32_t(kPage) << 16) | id; }

// Bit-level access; report includes the id byte when ids are in use.
// Out-of-range fields read as 0 / are not written (untrusted lengths).
int64_t get(const Field& f, std::span<const uint8_t> report, bool has_id);
void set(const Field& f, std::span<uint8_t> report, bool has_id, int64_t v);

// Decoded reports.
struct TrackingData {
    uint64_t t_us = 0;
    bool has_gaze = false, has_left = false, has_right = false, has_head = false;
    int32_t gaze_um[2]{};          // from the display's upper-left corner, µm
    int32_t left_um[3]{}, right_um[3]{};
    int32_t head_um[3]{};
};
struct CapabilitiesReport {
    int quality = 0;
    int32_t min_um = 0, opt_um = 0, max_um = 0, max_w_um = 0, max_h_um = 0;
};
struct ConfigurationReport {
    int vendor = 0, product = 0, date = 0;
    uint32_t serial = 0;
    int32_t cal_w_um = 0, cal_h_um = 0;
};
struct StatusReport {
    int config_status = 0; // 1 ready, 2 configuring, 3 screen setup, 4 calibration
    int sampling_hz = 0;
};

bool decode_tracking(const Descriptor& d, std::span<const uint8_t> r, TrackingData& out);
bool decode_capabilities(const Descriptor& d, std::span<const uint8_t> r, CapabilitiesReport& out);
bool decode_configuration(const Descriptor& d, std::span<const uint8_t> r, ConfigurationReport& out);
bool decode_status(const Descriptor& d, std::span<const uint8_t> r, StatusReport& out);

// Encoders (emulator side): fill a report of report_bytes() length.
std::vector<uint8_t> encode_tracking(const Descriptor& d, const TrackingData& t);
std::vector<uint8_t> encode_capabilities(const Descriptor& d, const CapabilitiesReport& c);
std::vector<uint8_t> encode_configuration(const Descriptor& d, const ConfigurationReport& c);
std::vector<uint8_t> encode_status(const Descriptor& d, const StatusReport& s);
std::vector<uint8_t> encode_control(const Descriptor& d, uint8_t mode_request);
int decode_control(const Descriptor& d, std::span<const uint8_t> r); // -1 if not a control report

// A report descriptor in the GazeHid layout (devices.md §4.3): tracking data
// 0x10 (8 x 8-bit timestamp, int32 gaze X/Y, left/right eye XYZ, head XYZ),
// features 0x11 capabilities, 0x12 configuration, 0x13 status, 0x14 control.
// with_head: include the head position collection as data.
std::vector<uint8_t> gazehid_descriptor(bool with_head = false);

} // namespace fovea::hid

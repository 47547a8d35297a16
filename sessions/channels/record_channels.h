// Every protocol record as a list of channels (label, unit, type, where in
// the record): what a recording stores per sample, what replay rebuilds a
// record from, and what an LSL outlet sends. One table per record type, so
// the three agree by construction.
//
// Values travel as doubles: float fields exactly; integers exactly below
// 2^53 (seq counters; CLOCK_MONOTONIC ns for 104 days of uptime;
// FOVEA_TIME_NONE = -2^63 is exact). Text fields (device status name and
// message) make the stream a string stream.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace fovea::sessions {

enum class Field : uint8_t { u8, u16, u32, u64, i64, f32, text };

struct ChannelDef {
    const char *label;
    const char *unit;
    const char *type; // the XDF/LSL channel type ("ScreenX", "PupilDiameter", ...)
    uint16_t offset;  // in the record
    Field field;
    uint16_t size;    // bytes of a text field
};

struct RecordLayout {
    uint32_t record_type;
    uint32_t record_size;
    const char *stream_type; // LSL stream type: "Gaze", "Head", "Markers", ...
    std::span<const ChannelDef> channels;
    bool text; // any text channel: the stream is a string stream
};

// nullptr for a record type without a layout.
const RecordLayout *layout_for(uint32_t record_type);

// Record → values (channels.size() doubles); allocation-free.
void to_values(const RecordLayout &l, const void *record, double *out);
// Record → strings (for text layouts; numbers in shortest round-trip form).
void to_strings(const RecordLayout &l, const void *record, std::string *out);
// Values → record (zeroed first; header type and size set). The inverse of to_values.
void from_values(const RecordLayout &l, std::span<const double> values, void *record);
void from_strings(const RecordLayout &l, std::span<const std::string> values, void *record);

} // namespace fovea::sessions

// XDF 1.0 constants: chunk tags, channel formats, the boundary signature.
// Spec: https://github.com/sccn/xdf/wiki/Specifications
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fovea::xdf {

// Everything the codec rejects (bad bytes, bad XML, I/O) is an Error whose
// message names where it happened.
struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

inline constexpr std::string_view kMagic = "XDF:";

enum class Tag : uint16_t {
    file_header = 1,
    stream_header = 2,
    samples = 3,
    clock_offset = 4,
    boundary = 5,
    stream_footer = 6,
};

// The <channel_format> values of an LSL stream header.
enum class Format : uint8_t { float32, double64, string, int8, int16, int32, int64 };

// The 16 bytes of every Boundary chunk (a resynchronisation marker).
inline constexpr std::array<uint8_t, 16> kBoundaryUuid = {0x43, 0xA5, 0x46, 0xDC, 0xCB, 0xF5, 0x41, 0x0F,
                                                          0xB3, 0x0E, 0xD5, 0x46, 0x73, 0x83, 0xCB, 0xE4};

std::string_view format_name(Format f);
std::optional<Format> parse_format(std::string_view name);
// Bytes of one value; 0 for strings (variable length).
size_t format_size(Format f);

} // namespace fovea::xdf

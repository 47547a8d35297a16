// Pure XDF encoders: each appends one complete chunk to a byte string,
// exactly as LabRecorder's xdfwriter lays it out (so pyxdf, the MATLAB
// importer and every other XDF reader load it).
#pragma once

#include "sessions/xdf/format.h"

#include <span>
#include <string>
#include <utility>
#include <vector>

namespace fovea::xdf {

// LabRecorder's file header XML.
inline constexpr std::string_view kFileHeaderXml = "<?xml version=\"1.0\"?><info><version>1.0</version></info>";

// "XDF:" and the FileHeader chunk.
void append_file_start(std::string &out, std::string_view file_header_xml = kFileHeaderXml);
void append_stream_header(std::string &out, uint32_t stream_id, std::string_view info_xml);
// n = timestamps.size() samples of channels values each (row-major), converted
// to format (numeric formats only; values are rounded toward zero for ints).
// Every sample carries its own 8-byte time stamp.
void append_samples(std::string &out, uint32_t stream_id, Format format, uint32_t channels,
                    std::span<const double> timestamps, std::span<const double> values);
// The same for a string stream: strings.size() == timestamps.size() * channels.
void append_string_samples(std::string &out, uint32_t stream_id, uint32_t channels,
                           std::span<const double> timestamps, std::span<const std::string> strings);
// collection_time is on the stream's clock; offset is recorder clock minus stream clock.
void append_clock_offset(std::string &out, uint32_t stream_id, double collection_time, double offset);
void append_boundary(std::string &out);
void append_stream_footer(std::string &out, uint32_t stream_id, std::string_view footer_xml);

// LabRecorder's footer XML (16 significant digits).
std::string footer_xml(double first_timestamp, double last_timestamp, uint64_t sample_count,
                       std::span<const std::pair<double, double>> clock_offsets);

} // namespace fovea::xdf

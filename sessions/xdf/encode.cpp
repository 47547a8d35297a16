#include "sessions/xdf/encode.h"

#include "sessions/xdf/chunk.h"

#include <cmath>
#include <cstring>
#include <sstream>

namespace fovea::xdf {

void append_file_start(std::string &out, std::string_view file_header_xml)
{
    out.append(kMagic);
    put_chunk_header(out, Tag::file_header, file_header_xml.size());
    out.append(file_header_xml);
}

void append_stream_header(std::string &out, uint32_t stream_id, std::string_view info_xml)
{
    put_chunk_header(out, Tag::stream_header, info_xml.size(), &stream_id);
    out.append(info_xml);
}

namespace {

template <class T> void put_value(std::string &out, T v)
{
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    out.append(b, sizeof v);
}

template <class T> void put_int(std::string &out, double v)
{
    // A NaN has no integer; 0 keeps the sample (and the file) well-formed.
    put_value<T>(out, std::isfinite(v) ? static_cast<T>(v) : T{0});
}

void put_numeric(std::string &out, Format f, double v)
{
    switch (f) {
    case Format::float32: put_value(out, static_cast<float>(v)); break;
    case Format::double64: put_value(out, v); break;
    case Format::int8: put_int<int8_t>(out, v); break;
    case Format::int16: put_int<int16_t>(out, v); break;
    case Format::int32: put_int<int32_t>(out, v); break;
    case Format::int64: put_int<int64_t>(out, v); break;
    case Format::string: throw Error("append_samples: a string stream needs append_string_samples");
    }
}

// [NumSamples] is a fixed 4-byte varlen, as LabRecorder writes it.
constexpr size_t kSampleCountBytes = 1 + 4;

} // namespace

void append_samples(std::string &out, uint32_t stream_id, Format format, uint32_t channels,
                    std::span<const double> timestamps, std::span<const double> values)
{
    const size_t n = timestamps.size();
    if (values.size() != n * channels)
        throw Error("append_samples: " + std::to_string(values.size()) + " values for " + std::to_string(n) +
                    " samples of " + std::to_string(channels) + " channels");
    const size_t content = kSampleCountBytes + n * (1 + 8 + channels * format_size(format));
    put_chunk_header(out, Tag::samples, content, &stream_id);
    put_fixlen32(out, static_cast<uint32_t>(n));
    for (size_t i = 0; i < n; ++i) {
        out.push_back(8);
        put_value(out, timestamps[i]);
        for (uint32_t c = 0; c < channels; ++c) put_numeric(out, format, values[i * channels + c]);
    }
}

void append_string_samples(std::string &out, uint32_t stream_id, uint32_t channels,
                           std::span<const double> timestamps, std::span<const std::string> strings)
{
    const size_t n = timestamps.size();
    if (strings.size() != n * channels)
        throw Error("append_string_samples: " + std::to_string(strings.size()) + " strings for " +
                    std::to_string(n) + " samples of " + std::to_string(channels) + " channels");
    std::string body;
    put_fixlen32(body, static_cast<uint32_t>(n));
    for (size_t i = 0; i < n; ++i) {
        body.push_back(8);
        put_value(body, timestamps[i]);
        for (uint32_t c = 0; c < channels; ++c) {
            const std::string &s = strings[i * channels + c];
            put_varlen(body, s.size());
            body += s;
        }
    }
    put_chunk_header(out, Tag::samples, body.size(), &stream_id);
    out += body;
}

void append_clock_offset(std::string &out, uint32_t stream_id, double collection_time, double offset)
{
    put_chunk_header(out, Tag::clock_offset, 16, &stream_id);
    put_value(out, collection_time);
    put_value(out, offset);
}

void append_boundary(std::string &out)
{
    put_chunk_header(out, Tag::boundary, kBoundaryUuid.size());
    out.append(reinterpret_cast<const char *>(kBoundaryUuid.data()), kBoundaryUuid.size());
}

void append_stream_footer(std::string &out, uint32_t stream_id, std::string_view footer_xml)
{
    put_chunk_header(out, Tag::stream_footer, footer_xml.size(), &stream_id);
    out.append(footer_xml);
}

std::string footer_xml(double first_timestamp, double last_timestamp, uint64_t sample_count,
                       std::span<const std::pair<double, double>> clock_offsets)
{
    std::ostringstream f;
    f.precision(16);
    f << "<?xml version=\"1.0\"?><info><first_timestamp>" << first_timestamp << "</first_timestamp><last_timestamp>"
      << last_timestamp << "</last_timestamp><sample_count>" << sample_count << "</sample_count><clock_offsets>";
    for (const auto &[t, v] : clock_offsets) f << "<offset><time>" << t << "</time><value>" << v << "</value></offset>";
    f << "</clock_offsets></info>";
    return f.str();
}

} // namespace fovea::xdf

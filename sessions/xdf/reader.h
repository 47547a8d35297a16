// Reads an XDF 1.0 file (any writer: LabRecorder, pyxdf's fixtures, ours)
// whole: every chunk of chunk_reader.h's parser collected into a Recording.
// To read a long file in bounded memory, use ChunkReader or read_outline().
// A truncated or damaged file is read up to its last complete chunk (and on
// past damage from the next Boundary chunk); what was wrong is listed in
// Recording::problems ("chunk at byte N: length beyond end of file"). A file
// that is not XDF at all is refused with an Error.
#pragma once

#include "sessions/xdf/format.h"
#include "sessions/xdf/xml.h"

#include <cstring>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace fovea::xdf {

// A stream header's channel_count above this is refused: the count sizes
// what is allocated per stream (its labels), and 2^20 holds a 640x480 RGB
// frame per sample.
constexpr size_t kMaxChannels = size_t(1) << 20;

struct Stream {
    uint32_t id = 0;
    std::string header_xml;
    std::string footer_xml; // empty when the footer never came (a crashed recorder)
    XmlNode info;           // the parsed <info> of the header
    std::string name, type, source_id;
    uint32_t channel_count = 0;
    Format format = Format::double64;
    double nominal_srate = 0;

    std::vector<double> timestamps;           // one per sample (deduced ones filled in)
    std::vector<double> values;               // numeric streams: samples × channels, row-major
    std::vector<uint8_t> raw;                 // int64 streams only: the values as stored (exact beyond 2^53)
    std::vector<std::string> strings;         // string streams: samples × channels
    std::vector<std::pair<double, double>> clock_offsets; // (collection time, offset)

    size_t sample_count() const { return timestamps.size(); }
    double value(size_t sample, size_t channel) const { return values[sample * channel_count + channel]; }
    // An int64 stream's stored value exactly (beyond 2^53 the double in values rounds).
    template <class T = int64_t> T typed(size_t sample, size_t channel) const
    {
        T v;
        std::memcpy(&v, raw.data() + (sample * channel_count + channel) * sizeof(T), sizeof(T));
        return v;
    }
    // The channel labels from desc/channels (empty strings where absent).
    std::vector<std::string> channel_labels() const;
};

struct Recording {
    std::string file_header_xml;
    std::vector<Stream> streams;
    std::vector<std::string> problems; // empty for a complete, clean file
    uint64_t bytes = 0;                // file size
    uint64_t bytes_read = 0;           // up to the end of the last good chunk

    const Stream *find(std::string_view name) const;
    bool complete() const { return problems.empty(); }
};

Recording parse(std::span<const uint8_t> bytes);
Recording read_file(const std::string &path); // Error names the path

} // namespace fovea::xdf

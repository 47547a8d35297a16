// The XDF chunk parser: reads a Source chunk by chunk and hands each one
// over decoded (stream headers parsed, samples as doubles). Two consumers:
// read_file()/parse() collect every chunk into a Recording; a streaming
// reader (read_outline(), the replay source) uses each chunk and forgets it,
// so its memory is one chunk whatever the length of the file.
//
// A truncated or damaged file is read up to its last complete chunk (and on
// past damage from the next Boundary chunk); what was wrong is listed in
// problems() ("chunk at byte N: length beyond end of file"). A file that is
// not XDF at all is refused with an Error.
#pragma once

#include "sessions/xdf/reader.h"
#include "sessions/xdf/chunk.h"
#include "sessions/xdf/source.h"

#include <map>
#include <string_view>

namespace fovea::xdf {

// The samples of one Samples chunk (buffers reused from chunk to chunk).
struct SampleBatch {
    std::vector<double> timestamps;   // one per sample (deduced ones filled in)
    std::vector<double> values;       // numeric streams: samples × channels (empty when values are skipped)
    std::vector<uint8_t> raw;         // int64 streams: the values as stored
    std::vector<std::string> strings; // string streams: samples × channels
    void clear();
};

struct Chunk {
    Tag tag = Tag::boundary;      // unknown tags are skipped, never returned
    uint64_t offset = 0;          // where the chunk begins in the file
    size_t stream = 0;            // stream chunks: the index into ChunkReader::streams()
    std::string_view xml;         // file header, stream footer: valid until the next next()
    double collection_time = 0, offset_value = 0; // clock offset
    SampleBatch samples;          // Samples chunks
};

class ChunkReader {
  public:
    // Checks the magic (Error "not an XDF file: ..." otherwise).
    // values = false decodes time stamps only (a pass that counts).
    explicit ChunkReader(Source &src, bool values = true);

    // The next chunk, decoded; false after the last readable one. Throws
    // Error when the first chunk is not a readable FileHeader, IoError when
    // the file cannot be read.
    bool next(Chunk &c);

    // Back to the first Samples chunk read so far (false, and nothing moves,
    // before one was read), keeping the stream headers parsed: a reader that
    // loops (the replay source) parses their XML once. Stream headers met
    // again on later passes are skipped, and damage found before is not
    // listed again, so a pass over a good file allocates nothing.
    bool rewind_to_first_samples();

    // Headers only: a Stream's sample vectors stay empty here.
    const std::vector<Stream> &streams() const { return streams_; }
    const std::vector<std::string> &problems() const { return problems_; }
    uint64_t bytes() const { return src_.size(); }
    uint64_t bytes_read() const { return bytes_read_; } // up to the end of the last good chunk

  private:
    bool read_one(Chunk &c, uint64_t start);
    void decode(Chunk &c, uint64_t start, std::span<const uint8_t> body, uint64_t body_at);
    size_t stream(uint32_t id, uint64_t start) const;
    void header(Cursor c, uint64_t start);
    void samples(Chunk &out, Cursor c, uint64_t start);
    bool resync(uint64_t from);

    Source &src_;
    bool values_;
    std::vector<Stream> streams_;
    std::vector<double> last_time_;    // per stream, for deduced time stamps
    std::map<uint32_t, size_t> index_; // stream id -> streams_ position
    std::vector<std::string> problems_;
    uint64_t pos_ = 0, bytes_read_ = 0;
    uint64_t high_ = 0;                // the furthest position read: chunks before it were decoded once
    uint64_t samples_at_ = 0;          // where the first Samples chunk begins (0: none yet)
    std::vector<double> samples_time_; // last_time_ just before it
    bool first_ = true, done_ = false;
};

// Every chunk of r into a Recording (what parse() and read_file() do).
Recording collect(ChunkReader &r);

} // namespace fovea::xdf

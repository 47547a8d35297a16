// An XDF file being written: chunks are encoded into a memory buffer and
// reach the file only at flush() (one write), and the disk at sync()
// (fdatasync), so the caller owns the durability policy. The file always
// ends on a chunk boundary: a failed write is cut back to the last complete
// chunk and reported, and the unwritten chunks stay buffered.
#pragma once

#include "sessions/xdf/encode.h"
#include "sessions/xdf/stream_info.h"

#include <span>
#include <string>
#include <utility>
#include <vector>

namespace fovea::xdf {

class Writer {
  public:
    // Creates (truncates) path and buffers the magic and the file header.
    explicit Writer(std::string path, std::string_view file_header_xml = kFileHeaderXml);
    ~Writer(); // closes without footers if close() was not called
    Writer(const Writer &) = delete;
    Writer &operator=(const Writer &) = delete;

    // Stream ids count from 1, in the order streams are added.
    uint32_t add_stream(const StreamInfo &info);
    void samples(uint32_t id, std::span<const double> timestamps, std::span<const double> values);
    void string_samples(uint32_t id, std::span<const double> timestamps, std::span<const std::string> strings);
    void clock_offset(uint32_t id, double collection_time, double offset);
    void boundary();

    // Writes everything buffered; throws Error (path, errno text) on failure.
    void flush();
    void sync();
    // Footers for every stream, flush, fdatasync, close.
    void close();

    const std::string &path() const { return path_; }
    uint64_t bytes_on_file() const { return on_file_; }
    size_t bytes_buffered() const { return buffer_.size(); }
    uint64_t samples_written(uint32_t id) const { return stream(id).count; }

  private:
    struct Stream {
        StreamInfo info;
        double first = 0, last = 0;
        uint64_t count = 0;
        std::vector<std::pair<double, double>> offsets;
    };
    Stream &stream(uint32_t id);
    const Stream &stream(uint32_t id) const;
    void note(Stream &s, std::span<const double> timestamps);

    std::string path_;
    int fd_ = -1;
    std::string buffer_;
    uint64_t on_file_ = 0;
    std::vector<Stream> streams_;
};

} // namespace fovea::xdf

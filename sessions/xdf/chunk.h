// XDF chunk framing: [NumLengthBytes][Length][Tag uint16][Content], all
// little-endian; Length counts the tag and the content. Variable-length
// integers are written as LabRecorder does: 1 byte below 256, else 4, else 8.
#pragma once

#include "sessions/xdf/format.h"

#include <span>
#include <string>

namespace fovea::xdf {

void put_u8(std::string &out, uint8_t v);
void put_u16(std::string &out, uint16_t v);
void put_u32(std::string &out, uint32_t v);
void put_u64(std::string &out, uint64_t v);
void put_f64(std::string &out, double v);
void put_varlen(std::string &out, uint64_t v);
// A fixed 4-byte varlen ([4][uint32]), as LabRecorder writes sample counts.
void put_fixlen32(std::string &out, uint32_t v);

// The chunk header for content_len bytes of content (the stream id, when
// given, is written here and counted as content).
void put_chunk_header(std::string &out, Tag tag, size_t content_len, const uint32_t *stream_id = nullptr);

// A bounds-checked little-endian cursor over bytes; every read past the end
// throws an Error naming the absolute file offset and what was being read.
class Cursor {
  public:
    Cursor(std::span<const uint8_t> bytes, uint64_t base_offset) : bytes_(bytes), base_(base_offset) {}
    uint8_t u8(const char *what);
    uint16_t u16(const char *what);
    uint32_t u32(const char *what);
    uint64_t u64(const char *what);
    double f64(const char *what);
    uint64_t varlen(const char *what);
    std::span<const uint8_t> take(size_t n, const char *what);
    size_t left() const { return bytes_.size() - pos_; }
    uint64_t offset() const { return base_ + pos_; }

  private:
    void need(size_t n, const char *what) const;
    std::span<const uint8_t> bytes_;
    uint64_t base_;
    size_t pos_ = 0;
};

} // namespace fovea::xdf

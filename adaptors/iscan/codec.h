// ISCAN binary serial output (DQW/ETL series), pure codec, no I/O.
// Record: 0x44 0x44, then N little-endian 16-bit words in the order the
// tracker's software is configured to send (devices.md §2.3). The word list
// is configuration. Words are read as signed int16 ([U] in the reference;
// P-CR differences can be negative). All-zero words = track loss.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fovea::iscan {

constexpr uint8_t kHeader = 0x44;
constexpr size_t kMaxWords = 32;

inline constexpr size_t record_bytes(size_t n_words) { return 2 + 2 * n_words; }

struct Record {
    int16_t w[kMaxWords]{};
    uint8_t n = 0;
    bool valid = false;   // false when every word is 0 (no pupil lock / blink)
    int64_t t_ns = 0;     // arrival of the header's first byte (host clock)
};

// Writes 0x44 0x44 + words; returns bytes written (0 if out is too small).
size_t encode(std::span<const int16_t> words, std::span<uint8_t> out);

// Known word names (docs/decode.md): a trailing "2" means the second eye.
// Unknown names are allowed (passed through as raw ints).
bool known_word(std::string_view name);
// Splits "a,b,c" into names; false (with *err) on empty or >kMaxWords names.
bool parse_word_list(std::string_view text, std::vector<std::string>& out, std::string* err);

struct DecoderStats {
    uint64_t records = 0;
    uint64_t garbage_bytes = 0; // bytes skipped while hunting for a header
    uint64_t resyncs = 0;       // lock lost after it was gained
};

// Streaming decoder. Bounded: buffers at most two records plus a header.
// Sync rules (devices.md §2.3: a data word may be 0x4444):
//  - hunting: a 44 44 at position p is accepted when either another 44 44
//    follows exactly one record later, or p is the first byte of a chunk
//    that arrived after an idle gap >= gap_ns, the record lies inside that
//    burst and the byte after it came after a gap again (the device's period
//    separates records on the wire; a late read can join two without one);
//  - locked: every record must start with 44 44. When bytes after it arrived
//    in the same read (the host fell behind and reads coalesced), or when the
//    record straddles an idle gap (it may be short a byte, its tail taken
//    from the next record), or when its last byte is 0x44 (a record short a
//    byte ends with the next one's header), the next header must follow it
//    too before it is emitted. Otherwise the lock is dropped and hunting resumes. A gap is
//    thus never a reason to drop bytes by itself, only to ask for proof; but
//    which record survives next to a fault does depend on where the gaps
//    fell, so a replay must hand over the logged chunks and times
//    (sim/replay_clock.h).
class Decoder {
public:
    // gap_ns = 0 disables the timing rule (pure byte capture, e.g. decode).
    explicit Decoder(size_t n_words, int64_t gap_ns = 0);
    // Feeds one chunk that arrived at t_ns; calls on_record(const Record&)
    // for each complete record, in order.
    template <typename F>
    void feed(std::span<const uint8_t> chunk, int64_t t_ns, F&& on_record) {
        bool chunk_start = true;
        bool gap = gap_ns_ > 0 && (last_t_ == INT64_MIN || t_ns - last_t_ >= gap_ns_);
        last_t_ = t_ns;
        for (size_t i = 0; i < chunk.size(); ++i) {
            push(chunk[i], t_ns, chunk_start && gap);
            chunk_start = false;
            while (step(i + 1 < chunk.size())) on_record(out_);
        }
    }
    const DecoderStats& stats() const { return st_; }
    bool locked() const { return locked_; }
    size_t n_words() const { return n_; }

private:
    void push(uint8_t b, int64_t t, bool after_gap);
    bool step(bool more);  // true when out_ holds a new record; more: chunk continues
    void drop(size_t k, bool garbage);
    bool header_at(size_t p) const { return buf_[p] == kHeader && buf_[p + 1] == kHeader; }
    bool straddles(size_t p) const; // the record at p holds an idle gap
    void emit(size_t p);

    size_t n_, len_, cap_;
    int64_t gap_ns_;
    int64_t last_t_ = INT64_MIN;
    std::vector<uint8_t> buf_;
    std::vector<int64_t> t_;
    std::vector<uint8_t> gapflag_;
    size_t size_ = 0;
    bool locked_ = false;
    Record out_;
    DecoderStats st_;
};

} // namespace fovea::iscan

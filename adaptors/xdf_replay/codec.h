// The replay source's codec: an XDF recording (sessions/xdf) back into the
// protocol records it was made from (sessions/channels), in time order,
// read from the file as it plays: memory stays bounded (a look-ahead of
// kLookAheadNs of recorded time plus one chunk) whatever the length.
// Pure: no clock, no daemon; the adaptor, tests and benches share it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fovea_protocol.h"
#include "sessions/xdf/chunk_reader.h"
#include "sessions/xdf/outline.h"

namespace fovea::sessions {
struct RecordLayout;
}

namespace fovea::replay {

// `fovea record` writes each stream's records in the order it read them, one
// chunk per stream every flush interval (≤ 100 ms), so a record comes in the
// file at most about one interval after any record stamped later. The
// reader merges the streams by t_host_ns over this much recorded time; a
// record that comes later than that (a file from another writer) is played
// when it comes, and counted in late().
constexpr int64_t kLookAheadNs = 2'000'000'000;

struct ReplayRecord {
    bool is_gaze = true;
    fovea_gaze_sample gaze{};
    fovea_head_pose head{};
    int64_t t_host_ns() const { return is_gaze ? gaze.h.t_host_ns : head.h.t_host_ns; }
};

// Records by t_host_ns, oldest first; after the first look-ahead's worth its
// storage is reused, so playing allocates nothing.
template <class Record> class TimeQueue {
  public:
    bool empty() const { return begin_ == v_.size(); }
    const Record &front() const { return v_[begin_]; }
    void pop() { ++begin_; }
    void clear() { v_.clear(), begin_ = 0; }
    // After its equals (a stable merge); nearly always at the back.
    void insert(const Record &r);

  private:
    std::vector<Record> v_;
    size_t begin_ = 0;
};

class ReplayReader {
  public:
    // One pass over the file (xdf::read_outline) checks what it holds;
    // throws std::runtime_error naming the file and what is wrong: not XDF,
    // neither stream present (with the streams it has), a stream whose
    // channels are not Fovea's gaze/head layout, no samples. An empty name
    // skips that stream.
    explicit ReplayReader(std::string path, const std::string &gaze_stream = "gaze",
                          const std::string &head_stream = "head");
    ~ReplayReader();

    // The next record by recorded t_host_ns (gaze first on a tie); false at
    // the end. Throws std::runtime_error when the file cannot be read.
    bool next(ReplayRecord &r);
    // Back to the first record (for a loop).
    void rewind();

    const xdf::Outline &outline() const { return outline_; }
    uint64_t gaze_count() const { return gaze_ ? gaze_->samples : 0; }
    uint64_t head_count() const { return head_ ? head_->samples : 0; }
    int64_t t0_ns() const { return t0_ns_; } // the first record's t_host_ns
    uint64_t late() const { return late_; }

  private:
    void read_chunk();
    bool ready() const;

    std::string path_;
    xdf::Outline outline_;
    const xdf::StreamOutline *gaze_ = nullptr, *head_ = nullptr;
    size_t gaze_index_ = SIZE_MAX, head_index_ = SIZE_MAX; // in the file's stream order
    const sessions::RecordLayout *gaze_layout_ = nullptr, *head_layout_ = nullptr;
    std::unique_ptr<xdf::Source> src_;
    std::unique_ptr<xdf::ChunkReader> chunks_;
    xdf::Chunk chunk_;
    bool eof_ = false;
    TimeQueue<fovea_gaze_sample> gaze_q_;
    TimeQueue<fovea_head_pose> head_q_;
    int64_t newest_ = INT64_MIN, played_ = INT64_MIN, t0_ns_ = 0;
    uint64_t late_ = 0;
};

} // namespace fovea::replay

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
// The look-ahead is also bounded in records (both streams together, plus the
// chunk being read): 2 s of two streams at 2 kHz is 8000. A file whose times
// do not advance (damaged, or all one stamp) would otherwise be queued whole
// before its first record plays; past the bound the earliest record plays at
// once, counted in early().
constexpr size_t kMaxQueued = 16384;
// A recorded time that moves by more than this from the record before it is a
// damaged stamp (a recording spans less than this between two records).
constexpr int64_t kMaxStepNs = 86'400'000'000'000; // a day

// A pass's recorded times as offsets from its first record, without
// overflow: a step of more than kMaxStepNs either way is closed up (the
// record keeps the time of the one before it) and counted in jumps(), so one
// wild stamp neither stalls the replay nor shifts every record after it, and
// offsets stay within ±2^62 ns whatever the file holds.
class Timeline {
  public:
    int64_t offset(int64_t t_host_ns);
    uint64_t jumps() const { return jumps_; }

  private:
    bool started_ = false;
    int64_t prev_ = 0, off_ = 0;
    uint64_t jumps_ = 0;
};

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
    size_t size() const { return v_.size() - begin_; }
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
    // Back to the first record (for a loop): the open file seeks back to its
    // first samples chunk; nothing is parsed again or allocated.
    void rewind();

    const xdf::Outline &outline() const { return outline_; }
    uint64_t gaze_count() const { return gaze_ ? gaze_->samples : 0; }
    uint64_t head_count() const { return head_ ? head_->samples : 0; }
    int64_t t0_ns() const { return t0_ns_; } // the first record's t_host_ns
    uint64_t late() const { return late_; }
    // Records played before the look-ahead was full, at kMaxQueued (this pass).
    uint64_t early() const { return early_; }
    size_t queued() const { return gaze_q_.size() + head_q_.size(); }
    const std::string &path() const { return path_; }

  private:
    void read_chunk();
    bool ready() const;
    bool looked_ahead() const;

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
    uint64_t late_ = 0, early_ = 0;
};

} // namespace fovea::replay

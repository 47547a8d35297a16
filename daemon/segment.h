// The daemon's shared-memory segment: creation (replacing a stale one and
// bumping the generation), the stream table, and the single-writer publish
// path. The API is the one fixed in the issue-8 contract; this implementation
// is core's minimal local one (classic streams at ids 0..6, further streams in
// the remaining entries of the 16-entry inline table, outside the classic
// stream_count so a 1.0 client never looks at them). The proto branch
// replaces the layout behind the same API.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fovea_protocol.h"

namespace fovea {

struct StreamSpec {
    std::string name;     // "gaze", "gaze@hmd", "actuator.state@arm"
    uint32_t record_type; // fovea_record_type (or a later type)
    uint32_t record_size; // bytes of one record
    uint32_t slot_count;  // power of two
};
using StreamId = uint32_t;
inline constexpr StreamId kNoStream = UINT32_MAX; // "no such stream" in routes and node wiring

// The seven 1.0 streams, ids 0..6, in id order, with their 1.0 names.
std::vector<StreamSpec> classic_streams();
// Whether name is a valid stream name: [a-z0-9_.]+ optionally "@" + a device
// name, at most 31 bytes.
bool valid_stream_name(std::string_view name);

class Segment {
public:
    // streams: classic_streams() first, then the rest. Throws
    // std::runtime_error with context. Unlinks any previous segment of
    // runtime_dir (its readers keep their mapping and see the new generation).
    Segment(const std::string& runtime_dir, std::vector<StreamSpec> streams);
    explicit Segment(const std::string& runtime_dir) : Segment(runtime_dir, classic_streams()) {}
    ~Segment();
    Segment(const Segment&) = delete;
    Segment& operator=(const Segment&) = delete;

    uint32_t stream_count() const { return uint32_t(specs_.size()); }
    const StreamSpec& spec(StreamId id) const { return specs_[id]; }
    std::optional<StreamId> find(std::string_view name) const;

    fovea_shm_header& header() { return *hdr_; }
    const fovea_shm_header& header() const { return *hdr_; }
    fovea_stream_desc& stream(StreamId id) { return hdr_->streams[id]; }
    const fovea_stream_desc& stream(StreamId id) const { return hdr_->streams[id]; }
    uint8_t* base() { return base_; }
    const uint8_t* base() const { return base_; }
    const std::string& name() const { return name_; }

    // The one place a record header is stamped by the daemon: type and size
    // from the spec, and seq. Producers set device_id, flags and the times.
    // Single writer per stream; lock-free, allocation-free. Returns the seq.
    uint64_t publish(StreamId id, void* record);

    // In-process watcher (the UDP publisher): publishing on a watched stream
    // also signals event_fd. One write, whatever the reader count.
    void watch(int event_fd);
    void set_watched(StreamId id, bool on);

    void heartbeat(int64_t now_ns);
    // STARTING -> RUNNING once the control socket listens: clients attach to
    // a segment only when they can also declare their needs.
    void mark_running();
    void mark_closed();

private:
    std::string name_;
    std::vector<StreamSpec> specs_;
    uint8_t* base_ = nullptr;
    size_t size_ = 0;
    fovea_shm_header* hdr_ = nullptr;
    std::atomic<uint64_t> watched_{0};
    std::atomic<int> watch_fd_{-1};
};

} // namespace fovea

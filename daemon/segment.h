// The daemon's shared-memory segment: creation (replacing a stale one and
// bumping the generation), stream layout, and the single-writer publish path.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "fovea_protocol.h"

namespace fovea {

struct StreamSpec {
    fovea_stream_id id;
    fovea_record_type type;
    const char* name;
    uint32_t slot_count; // power of two
};

// The fixed stream table of protocol v1.
const std::array<StreamSpec, FOVEA_STREAM_COUNT>& stream_specs();
const StreamSpec* stream_by_name(std::string_view name);

class Segment {
public:
    // Creates the segment for runtime_dir, unlinking any previous one (its
    // readers keep their mapping and notice the new generation).
    explicit Segment(const std::string& runtime_dir);
    ~Segment();
    Segment(const Segment&) = delete;
    Segment& operator=(const Segment&) = delete;

    fovea_shm_header& header() { return *hdr_; }
    const fovea_shm_header& header() const { return *hdr_; }
    fovea_stream_desc& stream(fovea_stream_id id) { return hdr_->streams[id]; }
    const fovea_stream_desc& stream(fovea_stream_id id) const { return hdr_->streams[id]; }
    uint8_t* base() { return base_; }
    const uint8_t* base() const { return base_; }
    const std::string& name() const { return name_; }

    // Single writer per stream: stamps seq, writes the slot, wakes waiters.
    // Returns the record's seq. Lock-free, allocation-free.
    uint64_t publish(fovea_stream_id id, void* record);

    // In-process watchers (the UDP publisher): publishing on a stream whose bit
    // is set in mask also signals event_fd. One write, whatever the reader count.
    void watch(int event_fd, uint32_t mask);

    void heartbeat(int64_t now_ns);
    // STARTING -> RUNNING once the control socket listens: clients attach to
    // a segment only when they can also declare their needs.
    void mark_running();
    void mark_closed();

private:
    std::string name_;
    uint8_t* base_ = nullptr;
    size_t size_ = 0;
    fovea_shm_header* hdr_ = nullptr;
    std::atomic<uint32_t> watch_mask_{0};
    std::atomic<int> watch_fd_{-1};
};

} // namespace fovea

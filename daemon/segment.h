// The daemon's shared-memory segment: creation (replacing a stale one and
// bumping the generation), the stream table, and the single-writer publish path.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fovea_protocol.h"
#include "wait_file.h"

namespace fovea {

// One stream the daemon declares (docs/protocol.md §2).
struct StreamSpec {
    std::string name;     // "gaze", "gaze@hmd", "seat.state"
    uint32_t record_type; // fovea_record_type (a later minor may add types)
    uint32_t record_size; // bytes of one record
    uint32_t slot_count;  // power of two
};

// Index in the segment's stream table; stable for one segment generation.
using StreamId = uint32_t;

// The seven streams of protocol 1.0, ids 0..6, in id order.
std::vector<StreamSpec> classic_streams();

// Why name is not a valid stream name ([a-z0-9_.]+ optionally "@" DEVICE,
// at most 31 bytes), or empty when it is.
std::string stream_name_error(std::string_view name);

class Segment {
public:
    // Creates the segment for runtime_dir with these streams (classic_streams()
    // first, then the rest), unlinking any previous one (its readers keep their
    // mapping and notice the new generation). Throws std::runtime_error naming
    // what is wrong.
    Segment(const std::string& runtime_dir, std::vector<StreamSpec> streams);
    ~Segment();
    Segment(const Segment&) = delete;
    Segment& operator=(const Segment&) = delete;

    uint32_t stream_count() const { return uint32_t(specs_.size()); }
    const StreamSpec& spec(StreamId id) const { return specs_[id]; }
    std::optional<StreamId> find(std::string_view name) const;

    fovea_shm_header& header() { return *hdr_; }
    const fovea_shm_header& header() const { return *hdr_; }
    fovea_stream_desc& stream(StreamId id) { return *descs_[id]; }
    const fovea_stream_desc& stream(StreamId id) const { return *descs_[id]; }
    uint8_t* base() { return base_; }
    const uint8_t* base() const { return base_; }
    const std::string& name() const { return name_; }

    // The one place the daemon stamps a record header: type and size from the
    // stream's spec, and seq. Producers set device_id, flags and the times.
    // Single writer per stream; lock-free, allocation-free. Returns the seq.
    // publish = commit (the record is in the ring: a spinning reader has it)
    // then notify (the wakes of sleeping readers, the watcher); the two halves
    // are apart only so the device runner can time them separately.
    uint64_t publish(StreamId id, void* record) {
        uint64_t seq = commit(id, record);
        notify(id, static_cast<const fovea_record_header*>(record)->t_host_ns);
        return seq;
    }
    uint64_t commit(StreamId id, void* record);
    void notify(StreamId id, int64_t t_host_ns);

    // In-process watcher (the UDP publisher): publishing on a watched stream
    // signals event_fd, once per sleep of the watcher: it announces the sleep
    // (watcher_sleeps), then checks the watched streams' write_seq once more
    // before it blocks, as §4.5's readers do; the first publish after the
    // announcement takes it and writes. So a sample and its derived records
    // cost the device threads one write, and none while the watcher is awake.
    void watch(int event_fd);
    void set_watched(StreamId id, bool on);
    void watcher_sleeps();
    void watcher_woke() { watcher_asleep_.store(false, std::memory_order_relaxed); }
    uint64_t watch_signals() const { return watch_signals_.load(std::memory_order_relaxed); } // writes so far

    // Counted waits (§4.5): a notify word is woken on a publish when a reader
    // announced a sleep on it, and otherwise at most once per interval_ns of
    // the records' host time; once such a wake finds a sleeper that did not
    // announce (a 1.0 reader), on every publish for the next 10 s. 0 = on
    // every publish, as 1.0 daemons did.
    void set_unannounced_wake_ns(int64_t interval_ns) { unannounced_wake_ns_ = interval_ns; }
    // FUTEX_WAKE syscalls made for stream id's notify word so far (tests and
    // benches).
    uint64_t wake_calls(StreamId id) const { return wake_[id].calls.load(std::memory_order_relaxed); }

    void heartbeat(int64_t now_ns);
    // STARTING -> RUNNING once the control socket listens: clients attach to
    // a segment only when they can also declare their needs.
    void mark_running();
    void mark_closed();

private:
    void lay_out(const std::string& runtime_dir);
    // Relaxed atomics: a stream's state has one writer, but notify_any's is
    // shared by every device thread (TSan found the race). Two threads may
    // both make the interval's wake; none is lost, which is all that matters.
    struct WakeState {
        std::atomic<int64_t> last_ns{INT64_MIN / 2}; // record time of the last wake (the first publish wakes)
        std::atomic<uint64_t> calls{0};              // FUTEX_WAKE syscalls made
        std::atomic<int64_t> legacy_until_ns{0};     // a silent sleeper was found: wake on every publish until then
    };
    void wake(uint32_t* word, bool waited, WakeState& w, int64_t t_ns);

    std::vector<StreamSpec> specs_;
    std::vector<fovea_stream_desc*> descs_; // by id: inline (classic) or in the stream table
    std::unique_ptr<std::atomic<bool>[]> watched_;
    std::string name_;
    uint8_t* base_ = nullptr;
    size_t size_ = 0;
    fovea_shm_header* hdr_ = nullptr;
    std::atomic<int> watch_fd_{-1};
    std::atomic<bool> watcher_asleep_{true}; // a watcher that never announced is signalled once
    std::atomic<uint64_t> watch_signals_{0};
    std::unique_ptr<WaitFile> waits_;
    std::unique_ptr<WakeState[]> wake_; // by id
    WakeState wake_any_;
    int64_t unannounced_wake_ns_ = 100'000'000; // [shm] unannounced_wake_us's default
};

} // namespace fovea

// The processing graph after the adaptors. Each node declares the streams it
// reads (inputs: a record there runs the node), the streams it only peeks at
// (side inputs: the newest head pose for the 3D gaze node) and the streams it
// writes. seal() sorts the nodes by those declarations and refuses a graph
// with a cycle, two writers of one stream or an input nothing writes. A node
// runs only while some subscriber needs one of its outputs, directly or
// through a downstream node ("skip what a scene doesn't need"). Nodes run on
// the thread of the device that fed their input, so a sample flows through
// the whole graph before the next one is read.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fovea_protocol.h"
#include "segment.h"
#include "stream_route.h"

namespace fovea {

struct DaemonConfig;

// Where a node sends what it computes: publishes the record and feeds it to
// the downstream nodes.
class Emitter {
public:
    virtual ~Emitter() = default;
    virtual void emit(StreamId stream, void* record) = 0;
    // Whether anyone needs this output now: a node with several outputs
    // computes only the wanted ones.
    virtual bool wanted(StreamId stream) const = 0;
};

// One node of the graph (the pure algorithms it wraps live in daemon/stages/).
class Node {
public:
    virtual ~Node() = default;
    virtual std::string_view name() const = 0;
    virtual std::span<const StreamId> inputs() const = 0;
    virtual std::span<const StreamId> side_inputs() const { return {}; }
    virtual std::span<const StreamId> outputs() const = 0;
    // One input record. Allocation-free; may emit zero or more records. The
    // segment stamps type, size and seq of what it emits; the node sets
    // device_id, flags and the times.
    virtual void process(StreamId input, const void* record, Emitter& out) = 0;
    // Called on the processing thread before the first record after the node
    // was idle: stale state from before the pause must not leak into output.
    virtual void reset() = 0;
    // New configuration (SIGHUP). Only called while no device thread runs.
    virtual void configure(const DaemonConfig&) {}
};

class StageGraph final : private Emitter {
public:
    explicit StageGraph(Segment& seg);

    // Streams written by devices (the graph's sources).
    void add_source(StreamId s);
    void add(std::unique_ptr<Node> n); // any order
    // Sorts the nodes by their declared inputs; throws std::runtime_error
    // naming the fault (cycle, two writers, an input nothing writes). Must
    // be called before the first feed().
    void seal();
    // A source record (already published) enters the graph.
    void feed(StreamId stream, const void* record);

    // Subscriber counts per stream changed: recompute which nodes run.
    // Thread-safe (control and UDP threads); never blocks the hot path.
    void set_demand(StreamId stream, int delta);
    int demand(StreamId stream) const;
    bool active(size_t node) const { return slots_[node]->active.load(std::memory_order_acquire); }
    size_t size() const { return slots_.size(); }
    // Node names in run order (after seal()).
    std::vector<std::string> order() const;

    // Reconfigures every node; the caller guarantees no device thread runs.
    void configure(const DaemonConfig& cfg);
    nlohmann::json describe() const; // for `fovea status`

private:
    void emit(StreamId stream, void* record) override;
    bool wanted(StreamId stream) const override { return needed_[stream].load(std::memory_order_relaxed); }
    void recompute(); // with mu_ held

    struct Slot {
        std::unique_ptr<Node> node;
        std::atomic<bool> active{false};
        std::atomic<bool> reset_pending{true};
        std::atomic<uint64_t> processed{0};
    };
    Segment& seg_;
    const uint32_t n_streams_;
    std::vector<std::unique_ptr<Slot>> slots_; // stable addresses; topological order after seal()
    std::vector<std::vector<Slot*>> readers_;  // per stream: the nodes it runs, in order
    std::vector<bool> source_;
    std::unique_ptr<std::atomic<int>[]> demand_;
    std::unique_ptr<std::atomic<bool>[]> needed_; // demanded, or read by an active node
    bool sealed_ = false;
    mutable std::mutex mu_;
};

} // namespace fovea

// The processing graph after the adaptors. Each stage declares the streams it
// reads and writes; a stage runs only while some subscriber needs one of its
// outputs, directly or through a downstream stage ("skip what a scene doesn't
// need"). Stages run on the eye source's thread, in declaration order, so a
// sample flows through the whole graph before the next one is read.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fovea_protocol.h"

namespace fovea {

class Segment;
struct DaemonConfig;

// Where a stage sends what it computes: publishes the record and feeds it to
// the downstream stages.
class Emitter {
public:
    virtual ~Emitter() = default;
    virtual void emit(fovea_stream_id stream, void* record) = 0;
    // Whether anyone needs this output now: a node with several outputs
    // computes only the wanted ones.
    virtual bool wanted(fovea_stream_id stream) const = 0;
};

class Stage {
public:
    virtual ~Stage() = default;
    virtual std::string_view name() const = 0;
    virtual std::span<const fovea_stream_id> inputs() const = 0;
    virtual std::span<const fovea_stream_id> outputs() const = 0;
    // One input record. Allocation-free; may emit zero or more records.
    virtual void process(fovea_stream_id input, const void* record, Emitter& out) = 0;
    // Called on the processing thread before the first record after the stage
    // was idle: stale state from before the pause must not leak into output.
    virtual void reset() = 0;
    // New configuration (SIGHUP). Only called while no device thread runs.
    virtual void configure(const DaemonConfig&) {}
};

class StageGraph final : private Emitter {
public:
    explicit StageGraph(Segment& seg);

    void add(std::unique_ptr<Stage> s); // in topological order
    // A source record (already published) enters the graph.
    void feed(fovea_stream_id stream, const void* record);

    // Subscriber counts per stream changed: recompute which stages run.
    // Thread-safe (control and UDP threads); never blocks the hot path.
    void set_demand(fovea_stream_id stream, int delta);
    int demand(fovea_stream_id stream) const;
    bool active(size_t stage) const { return slots_[stage]->active.load(std::memory_order_acquire); }
    size_t size() const { return slots_.size(); }

    // Reconfigures every stage; the caller guarantees no device thread runs.
    void configure(const DaemonConfig& cfg);
    nlohmann::json describe() const; // for `fovea status`

private:
    void emit(fovea_stream_id stream, void* record) override;
    bool wanted(fovea_stream_id stream) const override {
        return needed_[stream].load(std::memory_order_relaxed);
    }
    void recompute(); // with mu_ held

    struct Slot {
        std::unique_ptr<Stage> stage;
        std::atomic<bool> active{false};
        std::atomic<bool> reset_pending{true};
        std::atomic<uint64_t> processed{0};
    };
    Segment& seg_;
    std::vector<std::unique_ptr<Slot>> slots_; // stable addresses
    std::array<std::atomic<int>, FOVEA_STREAM_COUNT> demand_{};
    std::array<std::atomic<bool>, FOVEA_STREAM_COUNT> needed_{}; // demanded, or read by an active stage
    mutable std::mutex mu_;
    int depth_ = 0; // emit recursion guard
};

} // namespace fovea

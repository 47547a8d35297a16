// fovea-bench-throughput: how much the daemon's own sample path costs.
// Three figures (docs/benchmarks.md, "Throughput"):
//  - graph:    binocular samples per second through publish + the whole stage
//              graph with every derived stream demanded, on one pinned core;
//  - writer:   publish cost on one stream while 1..64 readers futex-wait on
//              it, and while as many wait paced (fovea_wait_paced);
//  - callgrind: instructions per sample (publish alone, and through the graph),
//              from two runs under valgrind that differ only in sample count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "keep_awake.h"

namespace fovea::bench {

struct GraphRateOptions {
    uint64_t samples = 200'000; // per round
    int rounds = 5;
    bool pin = true;
    bool graph = true;          // false: publish only (no stage graph)
    // Segment::set_unannounced_wake_ns: 100 ms is the daemon's default; 0 is
    // protocol 1.0's rule (a FUTEX_WAKE per publish), the "before" figure.
    int64_t unannounced_wake_ns = 100'000'000;
};
// Runs in a private runtime folder; returns the JSON figures.
nlohmann::json graph_rate(const GraphRateOptions& o);

struct WriterCostOptions {
    std::vector<int> readers{1, 8, 32, 64};
    double seconds = 2;  // per reader count
    double rate_hz = 2000;
    Awake keep_awake = Awake::off; // bench/common/keep_awake.h
    bool paced = false;      // readers wait with fovea_wait_paced instead of the futex
};
nlohmann::json writer_cost(const WriterCostOptions& o);

// Runs this binary under callgrind with --phase graph|publish at two sample
// counts; returns {instructions_per_sample...} or {"skipped": why}.
nlohmann::json callgrind_figures(const std::string& self_exe);

// A private runtime folder under /tmp, removed by the destructor.
class TempRuntime {
public:
    TempRuntime();
    ~TempRuntime();
    const std::string& path() const { return path_; }

private:
    std::string path_;
};

} // namespace fovea::bench

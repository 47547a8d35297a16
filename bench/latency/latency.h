// fovea bench latency: publish -> observe latency of shm (futex wait and
// spin), UDP and, for reference, LSL; and the writer's cost against readers.
#pragma once

#include <string>

#include "keep_awake.h"

namespace fovea::bench {

struct LatencyOptions {
    double seconds = 5;   // per phase
    double rate_hz = 2000;
    int readers = 0;      // 0 = the sweep 1, 8, 32
    bool pin = true;      // pin the spinning-reader phase
    bool json = false;    // one line instead of indented
    Awake keep_awake = Awake::off; // bench/common/keep_awake.h, docs/benchmarks.md
};

struct ReaderOptions {
    std::string mode = "shm_wait"; // shm_wait | shm_spin | shm_paced | udp
    double seconds = 3;
    std::string runtime_dir;
    int port = 0;
};

int run_latency(const LatencyOptions& o); // orchestrates fovead and reader processes
int run_reader(const ReaderOptions& o);   // one reader process

} // namespace fovea::bench

// One SCHED_IDLE busy thread per CPU: it runs only when nothing else can,
// so it never delays the daemon or a reader, but it keeps each vCPU from
// halting (on a VM an idle vCPU's wake-up costs a hypervisor exit). This
// models a lab machine set up for latency (idle=poll, no deep C-states).
#pragma once

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <thread>
#include <vector>

namespace fovea::bench {

class KeepAwake {
public:
    // cpus empty = every CPU.
    explicit KeepAwake(bool on, std::vector<int> cpus = {}) {
        if (!on) return;
        if (cpus.empty())
            for (int c = 0; c < int(std::thread::hardware_concurrency()); ++c) cpus.push_back(c);
        for (int c : cpus)
            threads_.emplace_back([this, c] {
                sched_param sp{};
                pthread_setschedparam(pthread_self(), SCHED_IDLE, &sp);
                cpu_set_t set;
                CPU_ZERO(&set);
                CPU_SET(c, &set);
                pthread_setaffinity_np(pthread_self(), sizeof set, &set);
                while (!stop_.load(std::memory_order_relaxed)) {
                }
            });
    }
    ~KeepAwake() {
        stop_ = true;
        for (auto& t : threads_) t.join();
    }
    KeepAwake(const KeepAwake&) = delete;
    KeepAwake& operator=(const KeepAwake&) = delete;

private:
    std::atomic<bool> stop_{false};
    std::vector<std::thread> threads_;
};

} // namespace fovea::bench

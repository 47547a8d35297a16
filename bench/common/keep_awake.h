// How a bench keeps the CPUs out of idle while it measures wake-ups. On a VM
// a halted vCPU's wake costs a hypervisor exit; a lab machine set up for
// latency does not halt (tuned's latency-performance, cyclictest, idle=poll).
//
// qos: hold the kernel's PM QoS request /dev/cpu_dma_latency at 0 µs while
//      the object lives: the cpuidle governor then keeps every CPU in its
//      polling state, which watches need_resched, so a wake needs no IPI.
//      Needs write access to the device (root on Debian).
// spinners: one SCHED_IDLE busy thread per CPU: it runs only when nothing else
//      can, so it never delays the daemon or a reader, but the CPU does not
//      halt. A wake still costs a reschedule IPI. Works unprivileged.
#pragma once

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "subprocess.h"

namespace CLI {
class App;
}

namespace fovea::bench {

enum class Awake { off, qos, spinners };

// --keep-awake[=qos|spinners] ("qos" when given bare) on a bench's command line.
void add_keep_awake_option(CLI::App& app, std::string& value, const std::string& phases);
// The option's text to a mode: qos falls back to spinners, with a note on
// stderr, where /dev/cpu_dma_latency cannot be written.
Awake resolve_keep_awake(const std::string& value);
const char* to_string(Awake a); // "off" | "pm_qos" | "spinners" (for the JSON)

class KeepAwake {
public:
    // cpus: where spinners run (empty = every CPU); a PM QoS request is machine-wide.
    explicit KeepAwake(Awake how, const Cpus& cpus = {});
    ~KeepAwake();
    KeepAwake(const KeepAwake&) = delete;
    KeepAwake& operator=(const KeepAwake&) = delete;

private:
    int qos_fd_ = -1;
    std::atomic<bool> stop_{false};
    std::vector<std::thread> threads_;
};

} // namespace fovea::bench

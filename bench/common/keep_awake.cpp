#include "keep_awake.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include <CLI/CLI.hpp>

#include "foundation/cpu_latency_qos.h"

namespace fovea::bench {

namespace {

void spin_idle_on(int cpu, const std::atomic<bool>& stop) {
    sched_param sp{};
    pthread_setschedparam(pthread_self(), SCHED_IDLE, &sp);
    set_thread_affinity({cpu});
    while (!stop.load(std::memory_order_relaxed)) {
    }
}

} // namespace

void add_keep_awake_option(CLI::App& app, std::string& value, const std::string& phases) {
    app.add_option("--keep-awake", value,
                   "keep the CPUs out of idle during " + phases +
                       ": qos holds /dev/cpu_dma_latency at 0 (falls back to spinners where it cannot), "
                       "spinners runs a SCHED_IDLE busy thread per CPU")
        ->expected(0, 1)
        ->default_str("qos")
        ->check(CLI::IsMember({"qos", "spinners"}));
}

Awake resolve_keep_awake(const std::string& value) {
    if (value.empty()) return Awake::off;
    if (value == "spinners") return Awake::spinners;
    const int fd = hold_cpu_latency(0); // every CPU polls while it is held
    if (fd < 0) {
        std::fprintf(stderr, "--keep-awake: cannot hold %s (%s); using SCHED_IDLE spinners instead\n", kCpuLatencyDevice,
                     std::strerror(-fd));
        return Awake::spinners;
    }
    close(fd);
    return Awake::qos;
}

const char* to_string(Awake a) {
    switch (a) {
    case Awake::qos: return "pm_qos";
    case Awake::spinners: return "spinners";
    case Awake::off: break;
    }
    return "off";
}

KeepAwake::KeepAwake(Awake how, const Cpus& cpus) {
    if (how == Awake::qos) {
        qos_fd_ = hold_cpu_latency(0); // resolve_keep_awake() found it writable
        if (qos_fd_ >= 0) return;
        std::fprintf(stderr, "--keep-awake: %s refused now (%s); spinners for this phase\n", kCpuLatencyDevice,
                     std::strerror(-qos_fd_));
    }
    if (how == Awake::off) return;
    Cpus on = cpus;
    if (on.empty())
        for (int c = 0; c < int(std::thread::hardware_concurrency()); ++c) on.push_back(c);
    for (int c : on) threads_.emplace_back(spin_idle_on, c, std::cref(stop_));
}

KeepAwake::~KeepAwake() {
    if (qos_fd_ >= 0) close(qos_fd_);
    stop_ = true;
    for (auto& t : threads_) t.join();
}

} // namespace fovea::bench

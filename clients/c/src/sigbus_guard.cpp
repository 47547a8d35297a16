// The SIGBUS guard. Signal handlers are process-wide, so its table is the one
// process-global of libfovea: fixed-size, lock-free, async-signal-safe.
#include "sigbus_guard.h"

#include <signal.h>
#include <sys/mman.h>

#include <atomic>
#include <cstdint>
#include <mutex>

namespace fovea::client {

namespace {

struct Guarded {
    std::atomic<int> used{0};        // claimed by a mapping (base set last, cleared first)
    std::atomic<uintptr_t> base{0};
    std::atomic<size_t> size{0};
    std::atomic<int> tripped{0};
};

constexpr int kSlots = 64; // mappings guarded at once (clients x restarts in flight)

struct GuardTable {
    Guarded slot[kSlots];
    struct sigaction previous {};
    std::once_flag installed;
};

GuardTable& table() {
    static GuardTable t; // see the file comment: a signal handler needs a process-wide table
    return t;
}

void on_sigbus(int sig, siginfo_t* si, void* ctx) {
    GuardTable& t = table();
    const auto a = reinterpret_cast<uintptr_t>(si->si_addr);
    for (Guarded& g : t.slot) {
        const uintptr_t b = g.base.load(std::memory_order_acquire);
        const size_t n = g.size.load(std::memory_order_acquire);
        if (b && a >= b && a - b < n) {
            // Zero pages over the whole mapping: the faulting load is retried and reads 0.
            void* p = mmap(reinterpret_cast<void*>(b), n, PROT_READ, MAP_PRIVATE | MAP_FIXED | MAP_ANONYMOUS, -1, 0);
            if (p != MAP_FAILED) {
                g.tripped.store(1, std::memory_order_release);
                return;
            }
        }
    }
    // Not ours: what the program had before us.
    const struct sigaction& prev = t.previous;
    if ((prev.sa_flags & SA_SIGINFO) && prev.sa_sigaction) {
        prev.sa_sigaction(sig, si, ctx);
    } else if (prev.sa_handler != SIG_DFL && prev.sa_handler != SIG_IGN) {
        prev.sa_handler(sig);
    } else {
        signal(SIGBUS, SIG_DFL); // the fault repeats on return and kills as it would have
    }
}

void install(GuardTable& t) {
    struct sigaction sa {};
    sa.sa_sigaction = on_sigbus;
    sa.sa_flags = SA_SIGINFO | SA_NODEFER | SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGBUS, &sa, &t.previous);
}

} // namespace

int guard_mapping(const void* base, size_t size) {
    GuardTable& t = table();
    std::call_once(t.installed, install, std::ref(t));
    for (int i = 0; i < kSlots; ++i) {
        int free_slot = 0;
        Guarded& g = t.slot[i];
        if (!g.used.compare_exchange_strong(free_slot, 1, std::memory_order_acq_rel)) continue;
        g.size.store(size, std::memory_order_release);
        g.tripped.store(0, std::memory_order_release);
        g.base.store(reinterpret_cast<uintptr_t>(base), std::memory_order_release);
        return i;
    }
    return -1;
}

void unguard_mapping(int slot) {
    if (slot < 0 || slot >= kSlots) return;
    Guarded& g = table().slot[slot];
    g.base.store(0, std::memory_order_release);
    g.used.store(0, std::memory_order_release);
}

bool guard_tripped(int slot) {
    return slot >= 0 && slot < kSlots && table().slot[slot].tripped.load(std::memory_order_acquire);
}

} // namespace fovea::client

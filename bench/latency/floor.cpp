// The least each Fovea phase can cost on this machine: three bare hand-offs
// between a producer thread and a consumer thread, and the timer:
//   futex_wake   - the shm_wait floor: a stamp, a FUTEX_WAKE, the sleeper runs;
//   cache_line   - the shm_spin floor: a 256-byte record in a 64-slot ring and
//                  a sequence store seen by a poller on another CPU, which
//                  copies each record it saw (both pinned, as that phase);
//   udp_loopback - the udp floor: one sendto over 127.0.0.1, a blocking recv;
//   timer        - the shm_paced floor: how late a clock_nanosleep to an
//                  absolute time returns (1 µs slack), which a paced reader
//                  pays whenever its timer, not its poll, finds the record.
// The producer paces itself at the phase's rate, as the tracker does.
#include "floor.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "fovea_os.h"
#include "stats.h"
#include "subprocess.h"

namespace fovea::bench {

namespace {

constexpr int kWarmup = 200;
constexpr uint32_t kStop = UINT32_MAX;
constexpr timeval kRecvTimeout{1, 0}; // a lost datagram ends the phase instead of hanging it

// The stamp of hand-off k lives in its own slot, so a consumer that falls
// behind reads the stamp of the sequence it saw, not a newer one.
struct Handoff {
    alignas(64) std::atomic<uint32_t> seq{0};
    alignas(64) int64_t stamp[64] = {};
    alignas(64) unsigned char ring[64][256] = {}; // cache_line's records, as ring slots
};

// Runs publish(k) at the rate for `seconds`; observe(last) returns the
// sequence it saw after last (kStop to end), and the latency is taken
// against that sequence's stamp.
nlohmann::json paced_handoff(double seconds, double rate, bool pinned, Handoff& h,
                             const std::function<void(uint32_t)>& publish,
                             const std::function<uint32_t(uint32_t last)>& observe) {
    std::vector<double> lat;
    const uint32_t count = uint32_t(seconds * rate);
    lat.reserve(count);
    std::thread consumer([&] {
        if (pinned) set_thread_affinity({1});
        uint32_t last = 0;
        for (;;) {
            const uint32_t k = observe(last);
            if (k == kStop) break;
            const int64_t t = fovea_mono_ns();
            if (k > kWarmup) lat.push_back(double(t - h.stamp[k % 64]) * 1e-3);
            last = k;
        }
    });
    std::thread producer([&] { // its own thread: pinning it must not pin the caller
        if (pinned) set_thread_affinity({0});
        fovea_precise_timers();
        const int64_t period = int64_t(1e9 / rate);
        int64_t due = fovea_mono_ns() + 10'000'000; // the consumer is waiting by then
        for (uint32_t k = 1; k <= count; ++k, due += period) {
            fovea_sleep_until_ns(due);
            h.stamp[k % 64] = fovea_mono_ns();
            publish(k);
        }
        fovea_sleep_until_ns(due + 5'000'000);
        publish(kStop);
    });
    producer.join();
    consumer.join();
    return summary_us(std::move(lat));
}

nlohmann::json futex_wake(double seconds, double rate) {
    Handoff h;
    auto* word = reinterpret_cast<uint32_t*>(&h.seq);
    return paced_handoff(
        seconds, rate, false, h,
        [&](uint32_t k) {
            h.seq.store(k, std::memory_order_release);
            fovea_futex_wake(word, 1);
        },
        [&](uint32_t last) {
            uint32_t k;
            while ((k = h.seq.load(std::memory_order_acquire)) == last) fovea_futex_wait(word, last, 200'000'000);
            return k;
        });
}

nlohmann::json cache_line(double seconds, double rate) {
    Handoff h;
    return paced_handoff(
        seconds, rate, true, h,
        [&](uint32_t k) {
            std::memset(h.ring[k % 64], int(k), sizeof h.ring[0]); // a ring slot is written before its seq
            h.seq.store(k, std::memory_order_release);
        },
        [&](uint32_t last) {
            // The reader copies the record it saw (after its stamp, as the
            // latency bench's reader does), so the writer finds slots shared.
            unsigned char copy[256];
            std::memcpy(copy, h.ring[last % 64], sizeof copy);
            asm volatile("" : : "r"(copy) : "memory");
            uint32_t k;
            while ((k = h.seq.load(std::memory_order_acquire)) == last) __builtin_ia32_pause();
            return k;
        });
}

nlohmann::json udp_loopback(double seconds, double rate) {
    const int rx = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0), tx = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (rx < 0 || tx < 0 || bind(rx, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        getsockname(rx, reinterpret_cast<sockaddr*>(&a), &len) != 0 ||
        setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &kRecvTimeout, sizeof kRecvTimeout) != 0) {
        if (rx >= 0) close(rx);
        if (tx >= 0) close(tx);
        return {{"error", std::string("udp socket: ") + std::strerror(errno)}};
    }
    Handoff h;
    unsigned char datagram[256] = {}; // about one gaze batch
    nlohmann::json out = paced_handoff(
        seconds, rate, false, h,
        [&](uint32_t k) {
            std::memcpy(datagram, &k, sizeof k);
            sendto(tx, datagram, sizeof datagram, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
        },
        [&](uint32_t) {
            unsigned char in[256];
            uint32_t k = kStop;
            if (recv(rx, in, sizeof in, 0) >= ssize_t(sizeof k)) std::memcpy(&k, in, sizeof k);
            return k;
        });
    close(rx);
    close(tx);
    return out;
}

nlohmann::json timer_lateness(double seconds, double rate) {
    std::vector<double> late;
    const uint32_t count = uint32_t(seconds * rate);
    late.reserve(count);
    std::thread sleeper([&] { // its own thread, as a paced reader's: the timer slack is per thread
        fovea_precise_timers();
        const int64_t period = int64_t(1e9 / rate);
        int64_t due = fovea_mono_ns() + period;
        for (uint32_t k = 0; k < count; ++k, due += period) {
            fovea_sleep_until_ns(due);
            if (k >= uint32_t(kWarmup)) late.push_back(double(fovea_mono_ns() - due) * 1e-3);
        }
    });
    sleeper.join();
    return summary_us(std::move(late));
}

} // namespace

nlohmann::json machine_floor(double seconds, double rate, Awake keep_awake) {
    nlohmann::json out;
    {
        KeepAwake awake(keep_awake);
        out["futex_wake"] = futex_wake(seconds, rate);
    }
    {
        KeepAwake awake(keep_awake, {0}); // as the spin phase: the poller keeps its own CPU awake
        out["cache_line"] = cache_line(seconds, rate);
    }
    {
        KeepAwake awake(keep_awake);
        out["udp_loopback"] = udp_loopback(seconds, rate);
    }
    {
        KeepAwake awake(keep_awake);
        out["timer"] = timer_lateness(seconds, rate);
    }
    return out;
}

} // namespace fovea::bench

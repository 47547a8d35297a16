// Publish cost on one stream while N readers futex-wait on it, readers
// passing the wake on as libfovea's do (docs/protocol.md §4.5): the writer
// wakes at most kWakeFanout, so its cost must not grow with N. Or while N
// libfovea readers wait paced (fovea_wait_paced), when it owes them no wake.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cmath>
#include <thread>

#include "fovea/fovea.h"
#include "fovea_ring.h"
#include "foundation/clock.h"
#include "foundation/futex.h"
#include "keep_awake.h"
#include "segment.h"
#include "stats.h"
#include "throughput.h"

namespace fovea::bench {

namespace {

// dir's wait file, mapped writable as a reader process maps it (§4.5).
fovea_wait_counts* map_wait_file(const std::string& dir) {
    int fd = open((dir + "/" FOVEA_WAIT_FILE).c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error("no wait file in " + dir);
    void* p = mmap(nullptr, sizeof(fovea_wait_counts), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) throw std::runtime_error("cannot map the wait file of " + dir);
    return static_cast<fovea_wait_counts*>(p);
}

// One protocol-level reader: libfovea's fovea_wait + fovea_latest loop,
// announcing its sleeps.
void reader_loop(const Segment& seg, uint32_t* waiting, const std::atomic<bool>& stop, std::atomic<uint64_t>& got) {
    const fovea_stream_desc& d = seg.stream(FOVEA_STREAM_GAZE);
    uint64_t cursor = fovea_ring_write_seq(&d);
    fovea_gaze_sample s;
    while (!stop.load(std::memory_order_relaxed)) {
        uint64_t end = fovea_ring_write_seq(&d);
        if (end <= cursor) {
            fovea_wait_announce(waiting);
            const uint32_t v = __atomic_load_n(&d.notify, __ATOMIC_SEQ_CST);
            if (fovea_ring_write_seq(&d) <= cursor) fovea_futex_wait(&d.notify, v, 200'000'000);
            fovea_wait_withdraw(waiting);
            end = fovea_ring_write_seq(&d);
            if (end <= cursor) continue;
            if (fovea_ring_read(seg.base(), &d, end - 1, &s, sizeof s) == FOVEA_RING_OK) got.fetch_add(1, std::memory_order_relaxed);
            cursor = end;
            if (fovea_wait_others(waiting)) futex_wake(const_cast<uint32_t*>(&d.notify), kWakeFanout); // pass it on
            continue;
        }
        if (fovea_ring_read(seg.base(), &d, end - 1, &s, sizeof s) == FOVEA_RING_OK) got.fetch_add(1, std::memory_order_relaxed);
        cursor = end;
    }
}

// A libfovea reader waiting with fovea_wait_paced (a timer, then a poll):
// nothing is owed to it, so the publish it waits for makes no wake syscall.
void paced_reader_loop(const std::string& dir, const std::atomic<bool>& stop, std::atomic<uint64_t>& got,
                       std::atomic<uint64_t>& records, std::atomic<uint64_t>& futex_waits) {
    fovea_client* c = nullptr;
    fovea_reader* r = nullptr;
    if (fovea_open(&c, dir.c_str()) == FOVEA_OK && fovea_reader_open(c, FOVEA_STREAM_GAZE, &r) == FOVEA_OK) {
        fovea_gaze_sample s[16];
        while (!stop.load(std::memory_order_relaxed)) {
            if (fovea_wait_paced(r, 100) != FOVEA_OK) continue;
            size_t n = 0;
            if (fovea_read_new(r, s, sizeof s, &n, nullptr) != FOVEA_OK || !n) continue;
            got.fetch_add(1, std::memory_order_relaxed);
            records.fetch_add(n, std::memory_order_relaxed);
        }
        fovea_wait_stats st{};
        st.size = sizeof st;
        if (fovea_wait_paced_stats(r, &st) == FOVEA_OK) futex_waits.fetch_add(st.futex, std::memory_order_relaxed);
    } else {
        std::fprintf(stderr, "fovea-bench-throughput: paced reader: %s\n", fovea_last_error());
    }
    fovea_reader_close(r);
    fovea_close(c);
}

} // namespace

nlohmann::json writer_cost(const WriterCostOptions& o) {
    nlohmann::json out = nlohmann::json::array();
    for (int n : o.readers) {
        TempRuntime rt;
        KeepAwake awake(o.keep_awake); // wakes then find a running vCPU, not a halted one
        Segment seg(rt.path(), classic_streams());
        seg.mark_running(); // libfovea's paced readers attach only to a running segment
        std::atomic<bool> stop{false};
        std::atomic<uint64_t> got{0}, records{0}, futex_waits{0};
        std::vector<std::thread> readers;
        fovea_wait_counts* waits = map_wait_file(rt.path());
        uint32_t* waiting = &waits->waiters[FOVEA_STREAM_GAZE];
        for (int i = 0; i < n; ++i)
            readers.emplace_back([&] {
                if (o.paced) paced_reader_loop(rt.path(), stop, got, records, futex_waits);
                else reader_loop(seg, waiting, stop, got);
            });
        sleep_for_ns(200'000'000); // every reader asleep (on the futex, or for paced ones on its first record)

        const int64_t period = int64_t(1e9 / o.rate_hz);
        const uint64_t count = uint64_t(o.seconds * o.rate_hz);
        std::vector<double> cost_us;
        cost_us.reserve(count);
        fovea_gaze_sample s{};
        s.h.type = FOVEA_REC_GAZE;
        s.h.size = sizeof s;
        int64_t next = mono_ns();
        for (uint64_t i = 0; i < count; ++i) {
            next += period;
            sleep_until_ns(next);
            s.h.t_host_ns = mono_ns();
            const int64_t t0 = mono_ns();
            seg.publish(FOVEA_STREAM_GAZE, &s);
            cost_us.push_back(double(mono_ns() - t0) * 1e-3);
        }
        stop = true;
        futex_wake_all(&seg.stream(FOVEA_STREAM_GAZE).notify);
        for (auto& t : readers) t.join();
        munmap(waits, sizeof *waits);
        nlohmann::json row = summary_us(cost_us);
        row["readers"] = n;
        row["wait"] = o.paced ? "paced" : "futex";
        if (o.paced) { // a paced reader takes every new record per wake; these say none was lost and how it waited
            auto per = [&](uint64_t v) { return std::round(double(v) / double(n) / double(count) * 1000) / 1000; };
            row["records_per_reader_per_publish"] = per(records.load());
            row["reader_futex_waits_per_publish"] = per(futex_waits.load());
        }
        row["wake_syscalls_per_publish"] = std::round(double(seg.wake_calls(FOVEA_STREAM_GAZE)) / double(count) * 1000) / 1000;
        row["keep_awake"] = to_string(o.keep_awake);
        row["reads_per_reader_per_publish"] = std::round(double(got.load()) / double(n) / double(count) * 1000) / 1000;
        out.push_back(row);
    }
    return out;
}

} // namespace fovea::bench

// Publish cost on one stream while N readers futex-wait on it, readers
// passing the wake on as libfovea's do (docs/protocol.md §4.5): the writer
// wakes at most kWakeFanout, so its cost must not grow with N.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <thread>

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

} // namespace

nlohmann::json writer_cost(const WriterCostOptions& o) {
    nlohmann::json out = nlohmann::json::array();
    for (int n : o.readers) {
        TempRuntime rt;
        KeepAwake awake(o.keep_awake); // wakes then find a running vCPU, not a halted one
        Segment seg(rt.path(), classic_streams());
        std::atomic<bool> stop{false};
        std::atomic<uint64_t> got{0};
        std::vector<std::thread> readers;
        fovea_wait_counts* waits = map_wait_file(rt.path());
        uint32_t* waiting = &waits->waiters[FOVEA_STREAM_GAZE];
        for (int i = 0; i < n; ++i) readers.emplace_back([&] { reader_loop(seg, waiting, stop, got); });
        sleep_for_ns(200'000'000); // every reader asleep on the futex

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
        row["keep_awake"] = o.keep_awake;
        row["reads_per_reader_per_publish"] = std::round(double(got.load()) / double(n) / double(count) * 1000) / 1000;
        out.push_back(row);
    }
    return out;
}

} // namespace fovea::bench

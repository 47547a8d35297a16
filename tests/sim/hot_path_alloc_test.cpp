// "No allocation per sample" (docs/architecture.md, "Hot path rules"), as a
// test: drivers run under the daemon's own device loop on a thread of their
// own, fed over a real pty (or, for the synthetic tracker, by its clock); the
// sink reads that thread's allocation counter at the warm-up sample and at
// the last, and the two must be equal. The skeleton is the template every new
// driver copies, so it is guarded with the others.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "alloc_count.h"
#include "daemon_process.h"
#include "device_loop.h"
#include "e2e_util.h"
#include "iscan/codec.h"
#include "pty.h"
#include "skeleton/codec.h"

using namespace fovea;
using namespace fovea::test;

namespace {

// The devices' timeouts are 10 s: a host stall must not become a loss (whose
// message allocates) inside the window.
constexpr uint64_t kWarm = 200, kEnd = 2200;

// Allocates nothing itself: counts samples and takes the two readings.
class CountingSink final : public SampleSink {
public:
    void gaze(fovea_gaze_sample&) override { sample(); }
    void head_pose(fovea_head_pose&) override { sample(); }
    void status(fovea_device_state, uint32_t, std::string_view) override {}
    uint64_t samples() const { return n_.load(); }
    uint64_t at_warm = 0, at_end = 0; // read after the loop thread joined

private:
    void sample() {
        const uint64_t n = n_.load(std::memory_order_relaxed) + 1;
        if (n == kWarm) at_warm = thread_allocations();
        if (n == kEnd) at_end = thread_allocations();
        n_.store(n);
    }
    std::atomic<uint64_t> n_{0};
};

struct Observer final : DeviceLoopObserver {
    const CountingSink& s;
    explicit Observer(const CountingSink& sink) : s(sink) {}
    uint64_t delivered() const override { return s.samples(); }
};

// Runs a under the device loop until kEnd samples arrived (or 20 s passed)
// and returns the allocations its thread made between kWarm and kEnd.
uint64_t steady_state_allocations(Adaptor& a) {
    CountingSink sink;
    Observer obs(sink);
    std::atomic<bool> stop{false};
    std::thread th([&] { run_device_loop(a, sink, stop, obs); });
    const bool done = eventually([&] { return sink.samples() >= kEnd; }, std::chrono::seconds(20));
    stop = true;
    th.join();
    EXPECT_TRUE(done) << "only " << sink.samples() << " samples of " << kEnd;
    return done ? sink.at_end - sink.at_warm : ~0ull;
}

// Writes bytes() until stop, a few records per write, about 1 ms apart, so
// the adaptor makes hundreds of reads (each with its own feed()).
template <typename F>
void stream(sim::Pty& pty, const std::atomic<bool>& stop, F bytes) {
    for (int i = 0; !stop; ++i) {
        std::string chunk;
        for (int j = 0; j < 4; ++j) chunk += bytes(4 * i + j);
        if (!pty.write_all(chunk.data(), chunk.size())) return;
        sleep_ms(1);
    }
}

} // namespace

TEST(HotPathAllocations, TheCounterSeesThisThreadsAllocationsOnly) {
    std::atomic<int> step{0};
    std::thread other([&] { // started first: creating a thread allocates on the creating one
        while (step.load() == 0) std::this_thread::yield();
        for (int i = 0; i < 10; ++i) allocate_once();
        step = 2;
    });
    const uint64_t before = thread_allocations();
    allocate_once();
    EXPECT_EQ(thread_allocations(), before + 1);
    step = 1;
    while (step.load() != 2) std::this_thread::yield();
    EXPECT_EQ(thread_allocations(), before + 1) << "another thread's allocations counted here";
    other.join();
}

TEST(HotPathAllocations, SkeletonDeliversWithoutAllocating) {
    sim::Pty pty(unique_path("alloc-skel"));
    pty.open();
    Background dev([&](std::atomic<bool>& stop) {
        std::string got;
        char b[64];
        while (!stop && got.find("S\n") == std::string::npos) got.append(b, pty.read_some(b, sizeof b, 50));
        if (!stop) pty.write_all("OK\n", 3);
        stream(pty, stop, [](int i) { return skeleton::encode({4000 * i, 100.0 + i % 500, 50.0, 3.0}); });
    });
    auto a = sim::make_adaptor(fmt::format("{{driver=\"skeleton\", path=\"{}\", timeout_ms=10000}}", pty.path()));
    EXPECT_EQ(steady_state_allocations(*a), 0u);
}

TEST(HotPathAllocations, IscanDeliversWithoutAllocating) {
    sim::Pty pty(unique_path("alloc-iscan"));
    pty.open();
    Background dev([&](std::atomic<bool>& stop) {
        stream(pty, stop, [](int i) {
            const int16_t w[3] = {int16_t(100 + i % 300), int16_t(200), int16_t(40)};
            uint8_t b[iscan::record_bytes(3)];
            return std::string(reinterpret_cast<char*>(b), iscan::encode(w, b));
        });
    });
    auto a = sim::make_adaptor(fmt::format("{{driver=\"iscan\", path=\"{}\", timeout_ms=10000, timing_sync=false, "
                                           "words=[\"por_h\", \"por_v\", \"pupil_d\"]}}",
                                           pty.path()));
    EXPECT_EQ(steady_state_allocations(*a), 0u);
}

TEST(HotPathAllocations, SyntheticDeliversWithoutAllocating) {
    auto a = sim::make_adaptor("{driver=\"synthetic\", rate_hz=4000}");
    EXPECT_EQ(steady_state_allocations(*a), 0u);
}

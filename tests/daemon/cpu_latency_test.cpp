// CpuLatencyRequest (daemon/cpu_latency.*): the kernel ABI is a native s32
// written to the open device, a failure is a warning that names the path and
// the errno text, and the request lasts exactly as long as the descriptor.
// The real /dev/cpu_dma_latency is read back where root can read it (reading
// 4 bytes gives the aggregate: the smallest request any process holds).
// Other processes (the benchmarks, the e2e tests) may hold requests of their
// own meanwhile, so each test uses its own value and compares sensibly.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cpu_latency.h"

using namespace fovea;

namespace {

std::vector<int32_t> words_of(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes{std::istreambuf_iterator<char>(in), {}};
    std::vector<int32_t> out(bytes.size() / sizeof(int32_t));
    std::memcpy(out.data(), bytes.data(), out.size() * sizeof(int32_t));
    EXPECT_EQ(bytes.size() % sizeof(int32_t), 0u) << "only whole s32 words are written";
    return out;
}

// The kernel's aggregate request, or nothing when the device cannot be read.
std::optional<int32_t> aggregate() {
    const int64_t v = read_cpu_latency();
    if (v < 0) errno = int(-v);
    return v >= 0 ? std::optional<int32_t>(int32_t(v)) : std::nullopt;
}

struct TempFile {
    std::string path;
    TempFile() {
        char p[] = "/tmp/fovea-cpu-latency-XXXXXX";
        int fd = mkstemp(p);
        if (fd >= 0) close(fd);
        path = p;
    }
    ~TempFile() { unlink(path.c_str()); }
};

} // namespace

TEST(CpuLatency, WritesEachRequestAsOneNativeS32ToTheHeldDescriptor) {
    TempFile f;
    CpuLatencyRequest r(f.path);
    EXPECT_FALSE(r.held());
    r.set(250);
    EXPECT_TRUE(r.held());
    r.set(0); // a change is written to the same descriptor (the file grows; the device keeps the last)
    EXPECT_EQ(words_of(f.path), (std::vector<int32_t>{250, 0}));
    EXPECT_EQ(r.describe(), (nlohmann::json{{"requested_us", 0}, {"held", true}, {"device", f.path}}));
    r.set(std::nullopt);
    EXPECT_FALSE(r.held());
    EXPECT_EQ(r.describe(), (nlohmann::json{{"requested_us", nullptr}, {"held", false}, {"device", f.path}}));
    EXPECT_EQ(words_of(f.path).size(), 2u) << "dropping writes nothing: closing is the release";
}

TEST(CpuLatency, ADeviceThatCannotBeOpenedIsAWarningNamingPathAndErrno) {
    const std::string missing = "/nonexistent-fovea/cpu_dma_latency";
    CpuLatencyRequest r(missing);
    testing::internal::CaptureStderr();
    r.set(3);
    const std::string log = testing::internal::GetCapturedStderr();
    EXPECT_FALSE(r.held());
    const std::string want = "cannot open " + missing + ": " + std::strerror(ENOENT);
    EXPECT_EQ(r.error(), want);
    EXPECT_EQ(r.describe()["error"], want);
    EXPECT_EQ(r.describe()["requested_us"], 3);
    EXPECT_NE(log.find("warning: cpu_wake_latency_us = 3: " + want + "; running without the request"),
              std::string::npos)
        << log;
    r.set(std::nullopt);
    EXPECT_EQ(r.error(), "") << "no request, no error";

    CpuLatencyRequest dir("/tmp"); // opens for writing fail on a directory with EISDIR, even for root
    testing::internal::CaptureStderr();
    dir.set(3);
    (void)testing::internal::GetCapturedStderr();
    EXPECT_FALSE(dir.held());
    EXPECT_EQ(dir.error(), std::string("cannot open /tmp: ") + std::strerror(EISDIR));
}

TEST(CpuLatency, TheKernelHoldsTheRequestUntilTheDescriptorCloses) {
    const std::optional<int32_t> before = aggregate();
    if (!before)
        GTEST_SKIP() << kCpuLatencyDevice << " is absent or not readable (" << std::strerror(errno)
                     << "): needs root on a kernel with PM QoS";
    constexpr int32_t kMine = 9, kLower = 8; // values no other test of the suite requests
    {
        CpuLatencyRequest r;
        r.set(kMine);
        ASSERT_TRUE(r.held()) << r.error();
        EXPECT_LE(*aggregate(), kMine);
        r.set(kLower);
        EXPECT_LE(*aggregate(), kLower) << "a changed value reaches the kernel";
    }
    if (*before != kLower) {
        EXPECT_NE(*aggregate(), kLower) << "the request went with its descriptor";
    }
}

// Raw device log: write/read round trip (hex and text payloads, events,
// header), and clear errors naming file:line for malformed logs.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <vector>
#include <fstream>
#include <random>

#include "device_log.h"

using namespace fovea;

namespace {
std::string tmp(const char* name) { return "/tmp/fovea_log_test_" + std::to_string(getpid()) + name; }
}

TEST(DeviceLog, RoundTrip) {
    std::string p = tmp("a.log");
    LogHeader h;
    h.device = "smi";
    h.transport = "udp";
    h.settings = {{"port", "5555"}, {"format", "%ET,%TU"}};
    h.fields["Notes"] = "unit test";
    h.mono_start_ns = 1'000'000'000;
    {
        DeviceLogWriter w(p, h, true);
        std::string line = "ET_SPL b 1 2 \"q\"\\\n";
        w.write(1'000'000'000, LogDir::ToDevice, std::span(reinterpret_cast<const uint8_t*>(line.data()), line.size()));
        const uint8_t bin[] = {0x44, 0x00, 0xFF};
        w.write(2'500'000'123, LogDir::ToHost, bin);
        w.event(3'000'000'000, "hangup");
    }
    DeviceLogReader r(p);
    EXPECT_EQ(r.header().device, "smi");
    EXPECT_EQ(r.header().transport, "udp");
    EXPECT_EQ(r.header().settings.at("format"), "%ET,%TU");
    EXPECT_EQ(r.header().fields.at("Notes"), "unit test");
    auto a = r.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->t_ns, 0);
    EXPECT_EQ(a->dir, LogDir::ToDevice);
    EXPECT_EQ(std::string(a->bytes.begin(), a->bytes.end()), "ET_SPL b 1 2 \"q\"\\\n");
    auto b = r.next();
    ASSERT_TRUE(b);
    EXPECT_EQ(b->t_ns, 1'500'000'123);
    EXPECT_EQ(b->bytes, (std::vector<uint8_t>{0x44, 0x00, 0xFF}));
    auto c = r.next();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->dir, LogDir::Event);
    EXPECT_EQ(c->event(), "hangup");
    EXPECT_FALSE(r.next());
    unlink(p.c_str());
}

TEST(DeviceLog, MalformedLinesNameFileAndLine) {
    std::string p = tmp("b.log");
    {
        std::ofstream f(p);
        f << "# Fovea-Device-Log: 1\n# Device: iscan\n0.1 < 44 44\n0.2 < 4g\n";
    }
    DeviceLogReader r(p);
    ASSERT_TRUE(r.next());
    try {
        r.next();
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(p + ":4:"), std::string::npos) << e.what();
    }
    {
        std::ofstream f(p);
        f << "hello\n";
    }
    EXPECT_THROW(DeviceLogReader r2(p), std::runtime_error);
    LogEntry e;
    std::string err;
    EXPECT_FALSE(parse_log_line("0.5 ? 44", e, &err));
    EXPECT_FALSE(parse_log_line("abc < 44", e, &err));
    EXPECT_FALSE(parse_log_line("0.5 < \"open", e, &err));
    unlink(p.c_str());
}

TEST(DeviceLog, RandomLinesAreRefusedOrParsedBoundedly) {
    std::mt19937 rng(4);
    const char alphabet[] = "0123456789. <>!\"\\xabcdefn";
    int ok = 0;
    for (int i = 0; i < 20000; ++i) {
        std::string l;
        size_t n = rng() % 80;
        for (size_t k = 0; k < n; ++k) l += alphabet[rng() % (sizeof alphabet - 1)];
        LogEntry e;
        std::string err;
        if (parse_log_line(l, e, &err)) {
            ++ok;
            EXPECT_LE(e.bytes.size(), l.size());
        } else {
            EXPECT_FALSE(err.empty());
        }
    }
    EXPECT_LT(ok, 20000);
}

// Found by fuzz_device_log (issue 11): a file refused while reading its header
// kept its FILE and descriptor open (the constructor threw, so the destructor
// never ran); a process replaying many bad logs ran out of descriptors.
TEST(DeviceLog, RefusedFilesDoNotKeepTheirDescriptor) {
    char path[] = "/tmp/fovea-log-test-XXXXXX";
    int fd = mkstemp(path);
    ASSERT_GE(fd, 0);
    close(fd);
    auto open_fds = [] {
        int n = 0;
        for (int f = 0; f < 4096; ++f) n += fcntl(f, F_GETFD) != -1;
        return n;
    };
    const int before = open_fds();
    for (const char* text : {"not a log\n", "# Fovea-Device-Log: 2\n", "# Fovea-Device-Log: 1\n# Notes: no device\n", ""}) {
        std::ofstream(path) << text;
        for (int i = 0; i < 50; ++i) EXPECT_THROW(fovea::DeviceLogReader r(path), std::runtime_error);
    }
    EXPECT_EQ(open_fds(), before);
    unlink(path);
}

// The writer had the reader's leak (issue 11): a header that cannot be
// written (here /dev/full: fopen succeeds, the flush fails with ENOSPC) threw
// from the constructor after fopen and kept the FILE and its descriptor.
TEST(DeviceLog, WriterRefusedAtItsHeaderDoesNotKeepItsDescriptor) {
    if (access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no writable /dev/full on this machine";
    auto open_fds = [] {
        int n = 0;
        for (int f = 0; f < 4096; ++f) n += fcntl(f, F_GETFD) != -1;
        return n;
    };
    fovea::LogHeader h;
    h.device = "iscan";
    h.transport = "serial";
    const int before = open_fds();
    for (int i = 0; i < 100; ++i) {
        try {
            fovea::DeviceLogWriter w("/dev/full", h, false);
            ADD_FAILURE() << "a header written to /dev/full was not refused";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(open_fds(), before);
}

// Disk full while recording (issue 11): a real 16 KiB tmpfs. The writer stops
// at its last whole line, the log's last line says why, every line before it
// still reads back, and writes after that are no-ops (the device streams on).
TEST(DeviceLog, DiskFullEndsTheLogWithTheReason) {
    if (geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
    char dir[] = "/tmp/fovea_full_XXXXXX";
    ASSERT_TRUE(mkdtemp(dir));
    if (std::system((std::string("mount -t tmpfs -o size=16k tmpfs ") + dir).c_str()) != 0) {
        rmdir(dir);
        GTEST_SKIP() << "cannot mount tmpfs here";
    }
    const std::string p = std::string(dir) + "/full.log";
    LogHeader h;
    h.device = "iscan";
    h.transport = "serial";
    h.mono_start_ns = 0;
    int written = 0;
    std::string failure;
    {
        DeviceLogWriter w(p, h, false);
        const std::vector<uint8_t> sample(40, 0xab); // 40 bytes -> a 130-byte hex line
        for (int i = 0; i < 1000 && !w.failed(); ++i, ++written) w.write(int64_t(i) * 1'000'000, LogDir::ToHost, sample);
        ASSERT_TRUE(w.failed()) << "16 KiB held 1000 lines?";
        failure = w.failure();
        w.write(2'000'000'000, LogDir::ToHost, sample); // after the failure: ignored, no crash
    }
    EXPECT_NE(failure.find("No space left on device"), std::string::npos) << failure;
    std::ifstream in(p);
    std::string line, last;
    while (std::getline(in, line)) last = line;
    EXPECT_EQ(last.rfind("# Stopped: ", 0), 0u) << last;
    EXPECT_NE(last.find("No space left on device"), std::string::npos) << last;
    DeviceLogReader r(p);
    int read = 0;
    while (auto e = r.next()) {
        EXPECT_EQ(e->bytes.size(), 40u);
        ++read;
    }
    EXPECT_GT(read, 50);
    EXPECT_LE(read, written);
    std::system((std::string("umount ") + dir).c_str());
    rmdir(dir);
}

// Issue 11 (UBSan): twelve digits of seconds overflowed int64 nanoseconds; such
// a time is refused with a reason, the largest one that fits still reads.
TEST(DeviceLog, TimesPastInt64NanosecondsAreRefused) {
    fovea::LogEntry e;
    std::string err;
    EXPECT_FALSE(fovea::parse_log_line("999999999999.000000000 < 44", e, &err));
    EXPECT_EQ(err, "time does not fit in 64-bit nanoseconds");
    EXPECT_FALSE(fovea::parse_log_line("9223372037.000000000 < 44", e, &err));
    ASSERT_TRUE(fovea::parse_log_line("9223372036.854775807 < 44", e, &err)) << err;
    EXPECT_EQ(e.t_ns, INT64_MAX);
    ASSERT_TRUE(fovea::parse_log_line("-9223372036.854775807 > 44", e, &err)) << err;
    EXPECT_EQ(e.t_ns, -INT64_MAX);
}

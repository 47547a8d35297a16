// The seat's CAN log (candump's log-file format): what the writer writes
// reads back frame for frame with directions, events and relative times;
// hand-written candump lines (can-utils' own examples, with and without the
// T/R suffix) parse; malformed lines are refused naming the line and why.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "canopen/candump_log.h"
#include "foundation/clock.h"

using namespace fovea;
using namespace fovea::seat_canopen;

namespace {

std::string temp(const std::string& tag) {
    return (std::filesystem::temp_directory_path() / ("fovea-candump-" + tag + "-" + std::to_string(getpid()))).string();
}

CanFrame frame(uint32_t id, std::initializer_list<uint8_t> d) {
    CanFrame f;
    f.id = id;
    for (uint8_t b : d) f.data[f.len++] = b;
    return f;
}

// A "log" that is one endless line, served through a FIFO: a writer thread
// sends `start`, then filler until the reader closes its end (or `cap`
// bytes went out). Returns how many bytes the reader took, at most.
class EndlessLine {
public:
    EndlessLine(const std::string& start, size_t cap) : path_(temp("fifo")) {
        std::filesystem::remove(path_);
        if (mkfifo(path_.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + path_);
        writer_ = std::thread([this, start, cap] {
            sigset_t pipe; // EPIPE, not the signal, when the reader is gone
            sigemptyset(&pipe);
            sigaddset(&pipe, SIGPIPE);
            pthread_sigmask(SIG_BLOCK, &pipe, nullptr);
            const int fd = open(path_.c_str(), O_WRONLY); // blocks until the reader opens
            if (fd < 0) return;
            const std::string filler(64 << 10, 'a');
            written_ = size_t(std::max<ssize_t>(0, write(fd, start.data(), start.size())));
            while (written_ < cap) {
                const ssize_t n = write(fd, filler.data(), filler.size());
                if (n <= 0) break;
                written_ += size_t(n);
            }
            close(fd);
        });
    }
    ~EndlessLine() {
        if (writer_.joinable()) writer_.join();
        std::filesystem::remove(path_);
    }
    const std::string& path() const { return path_; }
    size_t written() {
        writer_.join();
        return written_;
    }

private:
    std::string path_;
    std::thread writer_;
    size_t written_ = 0;
};

} // namespace

TEST(CandumpLog, WhatTheWriterWritesReadsBack) {
    const std::string p = temp("rt");
    LogHeader h;
    h.device = "seat_canopen";
    h.fields["Fovea-Config"] = "{ driver = \"seat_canopen\", bus = \"socketcan:can0\" }";
    const int64_t t0 = mono_ns();
    {
        CandumpWriter w(p, h, "can0");
        w.frame(t0, frame(0x000, {0x80, 0x01}), true);
        w.frame(t0 + 1'500'000, frame(0x581, {0x60, 0x16, 0x10, 0x01, 0, 0, 0, 0}), false);
        w.event("reopen");
        w.frame(t0 + 2'000'000, frame(0x080, {}), true);
        w.event("close");
    }
    std::ifstream in(p);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, "# Fovea-Device-Log: 1");
    const CandumpLog log = read_candump_log(p);
    EXPECT_EQ(log.header.device, "seat_canopen");
    EXPECT_EQ(log.header.transport, "can");
    EXPECT_EQ(log.header.fields.at("Fovea-Config"), h.fields["Fovea-Config"]);
    ASSERT_EQ(log.entries.size(), 5u);
    EXPECT_EQ(log.entries[0].frame.id, 0x000u);
    EXPECT_TRUE(log.entries[0].tx);
    EXPECT_EQ(log.entries[0].t_ns, 0);
    EXPECT_EQ(log.entries[1].frame.id, 0x581u);
    EXPECT_FALSE(log.entries[1].tx);
    EXPECT_EQ(log.entries[1].frame.len, 8);
    EXPECT_EQ(log.entries[1].frame.data[1], 0x16);
    EXPECT_NEAR(double(log.entries[1].t_ns), 1.5e6, 1e3) << "microsecond stamps";
    EXPECT_EQ(log.entries[2].kind, CandumpEntry::Kind::Event);
    EXPECT_EQ(log.entries[2].event, "reopen");
    EXPECT_EQ(log.entries[3].frame.len, 0) << "SYNC carries no data";
    EXPECT_EQ(log.entries[4].event, "close");
    EXPECT_TRUE(looks_like_candump(p));
    std::filesystem::remove(p);
}

TEST(CandumpLog, ParsesCandumpLinesWithAndWithoutDirection) {
    CandumpEntry e;
    std::string why;
    ASSERT_TRUE(parse_candump_line("(1436509053.249713) can0 123#DEADBEEF", e, &why)) << why;
    EXPECT_EQ(e.frame.id, 0x123u);
    EXPECT_EQ(e.frame.len, 4);
    EXPECT_EQ(e.frame.data[0], 0xDE);
    EXPECT_EQ(e.frame.data[3], 0xEF);
    EXPECT_FALSE(e.tx) << "no suffix: as received (candump's own logs)";
    EXPECT_EQ(e.t_ns, 1436509053249713000LL);
    ASSERT_TRUE(parse_candump_line("(1436509053.249713) vcan0 701#05 T", e, &why)) << why;
    EXPECT_TRUE(e.tx);
    ASSERT_TRUE(parse_candump_line("(0000000001.000000) unix0 080# R", e, &why)) << why;
    EXPECT_EQ(e.frame.len, 0);
    EXPECT_FALSE(e.tx);
}

TEST(CandumpLog, RefusesMalformedLinesSayingWhy) {
    CandumpEntry e;
    const std::pair<const char*, const char*> bad[] = {
        {"can0 123#00", "expected"},
        {"(1.25) can0 123#00", "6 decimal places"},
        {"(1.000000) can0 12345678#00", "11-bit"},
        {"(1.000000) can0 800#00", "above 0x7FF"},
        {"(1.000000) can0 123#0", "bad hex"},
        {"(1.000000) can0 123#001122334455667788", "more than 8"},
        {"(1.000000) can0 123#R", "remote"},
        {"(1.000000) can0 123##1", "CAN FD"},
        {"(1.000000) can0 123#00 X", "T or R"},
        {"(1.000000) can0 1G3#00", "bad hex in the identifier"},
        // fuzz_candump: 13 digits of seconds overflowed int64 nanoseconds (UBSan); sscanf also took signs and blanks
        {"(1797717869869.488989) unix0 602#2FC2600132000000 T", "1 to 10 digits of seconds"},
        {"(9999999999.000000) can0 123#00", "64-bit nanoseconds"},
        {"(-1.000000) can0 123#00", "1 to 10 digits of seconds"},
        {"( 1.000000) can0 123#00", "1 to 10 digits of seconds"},
        {"(1.-00001) can0 123#00", "6 decimal places"},
        {"(1.+00001) can0 123#00", "6 decimal places"},
    };
    for (const auto& [line, reason] : bad) {
        std::string why;
        EXPECT_FALSE(parse_candump_line(line, e, &why)) << line;
        EXPECT_NE(why.find(reason), std::string::npos) << line << " -> " << why;
    }
    ASSERT_TRUE(parse_candump_line("(9223372035.999999) can0 123#00", e, nullptr)); // the last second that fits
    EXPECT_EQ(e.t_ns, 9'223'372'035'999'999'000);
    const std::string p = temp("bad");
    std::ofstream(p) << "# Transport: can\n(1.000000) can0 123#00 T\n(0.500000) can0 124#00 R\n";
    try {
        read_candump_log(p);
        ADD_FAILURE() << "time running backwards must be refused";
    } catch (const std::runtime_error& x) {
        EXPECT_NE(std::string(x.what()).find(p + ":3: time runs backwards"), std::string::npos) << x.what();
    }
    std::ofstream(p) << "# Transport: can\n(1.000000) can0 123#0 T\n";
    try {
        read_candump_log(p);
        ADD_FAILURE() << "a bad frame line must be refused";
    } catch (const std::runtime_error& x) {
        EXPECT_NE(std::string(x.what()).find(p + ":2: bad hex in the data"), std::string::npos) << x.what();
    }
    std::filesystem::remove(p);
}

// Before: std::getline took a whole line before its length was checked (a
// 300 MiB line: 529 MB peak in fovea-sim). Now the reader stops at the 1 MiB
// bound, naming file and line; 64 MiB are on offer, little is taken.
TEST(CandumpLog, AnEndlessLineIsRefusedAtTheBoundWhileReading) {
    constexpr size_t kOffered = size_t(64) << 20, kTaken = size_t(8) << 20;
    {
        EndlessLine f("# Transport: can\n(", kOffered);
        try {
            read_candump_log(f.path());
            ADD_FAILURE() << "a line over 1 MiB must be refused";
        } catch (const std::runtime_error& x) {
            EXPECT_NE(std::string(x.what()).find(f.path() + ":2: line longer than 1048576 bytes"), std::string::npos)
                << x.what();
        }
        EXPECT_LT(f.written(), kTaken) << "the reader took the line whole before refusing it";
    }
    {
        EndlessLine f("(", kOffered);
        EXPECT_TRUE(looks_like_candump(f.path())); // its start says so; reading it then refuses the line
        EXPECT_LT(f.written(), kTaken);
    }
    const std::string p = temp("exact");
    std::ofstream(p) << "# Transport: can\n# " << std::string((1 << 20) - 2, 'x') << "\n(1.000000) can0 123#00 T\n";
    EXPECT_EQ(read_candump_log(p).entries.size(), 1u) << "a line of exactly 1 MiB is within the bound";
    std::ofstream(p) << "# Transport: can\n# " << std::string((1 << 20) - 1, 'x') << "\n";
    EXPECT_THROW(read_candump_log(p), std::runtime_error) << "one byte more is not";
    std::filesystem::remove(p);
}

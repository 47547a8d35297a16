// The serial emulators pace bytes as a UART does (10 bits per byte at the
// configured baud, 8N1): a host reading the real pty gets a record's first
// byte when that byte is on the line, not when the record's last one is.
// Checked against the emulator's own schedule (truth t_first_ns / t_ns):
// causality bounds that cannot fail on a loaded machine, and medians with
// wide margins for the spread of the bytes over the record's wire time, over
// the records that neither a late emulator thread nor a stalled reader hit.
#include <gtest/gtest.h>

#include <algorithm>

#include "e2e_util.h"
#include "iscan_emulator.h"
#include "serial_port.h"

using namespace fovea;
using namespace fovea::test;

namespace {

int64_t median(std::vector<int64_t> v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

struct Read {
    size_t end;   // stream offset after this read
    int64_t t_ns; // when the host had it
};

} // namespace

TEST(SerialPacing, IscanBytesArriveAtTheLineRate) {
    constexpr int kBaud = 9600;                          // slow enough that a record's wire time is long:
    constexpr int64_t kByteNs = 10'000'000'000LL / kBaud; // 1.04 ms per byte, 14.6 ms per 14-byte record
    std::string link = unique_path("pacing");
    sim::IscanEmuOptions o;
    o.serial.link = link;
    o.serial.baud = kBaud;
    o.serial.rate_hz = 40; // 25 ms period: the line idles 10 ms between records
    o.serial.truth_path = link + ".truth";
    o.start_byte = -1;     // streams from power-up
    sim::IscanEmulator e(o);
    e.start();
    SerialSettings ss;
    ss.baud = kBaud;
    SerialPort port(link, ss); // open before the first record leaves

    std::vector<uint8_t> bytes;
    std::vector<Read> reads;
    // Reads until `want` bytes arrived (0 = no count) or `ns` passed.
    auto read_for = [&](int64_t ns, bool until_quiet, size_t want) {
        int64_t end = mono_ns() + ns;
        uint8_t buf[256];
        while (mono_ns() < end && (!want || bytes.size() < want)) {
            int64_t t = 0;
            size_t n = port.read(buf, 20, &t);
            if (!n && until_quiet) return;
            if (!n) continue;
            bytes.insert(bytes.end(), buf, buf + n);
            reads.push_back({bytes.size(), t});
        }
    };
    // Observe until kWant records arrived, not for a fixed window: a host
    // stall then costs time, not records (the judging below uses the
    // emulator's own send times, so a stall cannot fake or hide pacing).
    constexpr size_t kLen = 14, kWant = 48; // 1.2 s at 40 Hz; 10 s is only a deadline
    {
        Background b([&](std::atomic<bool>& s) { e.run(s); });
        read_for(10'000'000'000, false, kWant * kLen);
        b.finish();
    }
    read_for(500'000'000, true, 0);
    auto truth = read_jsonl(o.serial.truth_path);
    unlink(o.serial.truth_path.c_str());

    const size_t len = kLen;
    size_t n = std::min(truth.size(), bytes.size() / len);
    ASSERT_GE(n, kWant) << "records from a 40 Hz emulator within the 10 s deadline";
    auto t_of = [&](size_t off) { // the read that delivered stream byte off
        return std::lower_bound(reads.begin(), reads.end(), off + 1, [](const Read& r, size_t o) { return r.end < o; })->t_ns;
    };
    std::vector<int64_t> first_late, spread;
    size_t early_first = 0, judged = 0;
    for (size_t j = 0; j < n; ++j) {
        ASSERT_EQ(bytes[j * len], 0x44) << "record " << j;
        ASSERT_EQ(bytes[j * len + 1], 0x44) << "record " << j;
        int64_t t_first = truth[j]["t_first_ns"].get<int64_t>(), t_last_written = truth[j]["t_ns"].get<int64_t>();
        int64_t t_last_due = t_first + int64_t(len - 1) * kByteNs;
        int64_t first = t_of(j * len), last = t_of(j * len + len - 1);
        // Causality: nothing reaches the host before it is on the line.
        EXPECT_GE(first, t_first) << "record " << j;
        EXPECT_GE(last, t_last_due) << "record " << j;
        EXPECT_GE(t_last_written, t_last_due) << "record " << j;
        // Pacing is judged on the records a host stall left alone: the
        // emulator wrote the last byte when due (a late emulator thread sends
        // what fell due at once) and our reader had caught up, waiting in
        // read(), before the record's first byte (a stalled reader reads a
        // backlog whole). Causality above holds for every record.
        const bool emulator_on_time = t_last_written - t_last_due < 3'000'000;
        const bool reader_waiting = j > 0 && t_of(j * len - 1) < t_first;
        if (!emulator_on_time || !reader_waiting) continue;
        ++judged;
        // Pacing: the first byte is readable before the last one is due (a
        // whole-record write would hand it over only after t_last_due).
        early_first += first < t_last_due;
        first_late.push_back(first - t_first);
        spread.push_back(last - first);
    }
    ASSERT_GE(judged, kWant / 4) << "records a host stall left alone, of " << n;
    EXPECT_GT(early_first, judged / 2) << "first bytes handed over before their record's last byte was due";
    EXPECT_LT(median(first_late), int64_t(len - 1) * kByteNs / 2) << "first byte, median lateness";
    EXPECT_GT(median(spread), int64_t(len - 1) * kByteNs / 2) << "a record's bytes spread over its wire time";
}

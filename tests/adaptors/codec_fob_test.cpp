// Flock of Birds codec: the reference's test vectors (devices.md §1.4, the
// laserBIRD worked example), every record format in plain and group mode,
// phasing-bit resync, host-command parsing, bounded work on random bytes.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

#include "fob/codec.h"

using namespace fovea::fob;

TEST(FobCodec, ReferenceVectors) {
    uint8_t b[2];
    encode_word(from_inches(12.0, 36), true, b);
    EXPECT_EQ(b[0], 0xAA);
    EXPECT_EQ(b[1], 0x15);
    EXPECT_EQ(decode_word(b[0], b[1]), 10920);
    encode_word(from_inches(-12.0, 36), false, b);
    EXPECT_EQ(b[0] | 0x80, 0xD5); // table shows the first-word form
    EXPECT_EQ(b[1], 0x6A);
    EXPECT_EQ(decode_word(b[0], b[1]), -10924);
    encode_word(-32768, true, b);
    EXPECT_EQ(b[0], 0x80);
    EXPECT_EQ(b[1], 0x40);
    encode_word(32767, true, b);
    EXPECT_EQ(b[0], 0xFF);
    EXPECT_EQ(b[1], 0x3F);
    EXPECT_EQ(decode_word(0xFF, 0x3F), 32764);
    encode_word(from_degrees(90), false, b);
    EXPECT_EQ(b[0], 0x00);
    EXPECT_EQ(b[1], 0x20);
    EXPECT_DOUBLE_EQ(to_degrees(decode_word(0x80, 0x20)), 90.0);
    // laserBIRD manual p.45: LS 11001000, MS 00001000 -> 0x1120.
    EXPECT_EQ(decode_word(0b11001000, 0b00001000), 0x1120);
}

TEST(FobCodec, AllFormatsRoundTripInPlainGroupAndButtonModes) {
    const Format fs[] = {Format::Position, Format::Angles,     Format::Matrix, Format::PosAngles,
                         Format::PosMatrix, Format::Quaternion, Format::PosQuat};
    for (Format f : fs)
        for (int mode = 0; mode < 4; ++mode) {
            Layout l{f, bool(mode & 1), bool(mode & 2)};
            Decoder d(l);
            std::vector<uint8_t> s{0x01, 0x02}; // leading garbage without phasing bits
            for (int addr = 1; addr <= 3; ++addr) {
                Record r;
                r.n = uint8_t(words_of(f));
                for (int k = 0; k < r.n; ++k) r.w[k] = int16_t((k * 4000 - 20000 + addr * 4) & ~3);
                r.addr = uint8_t(addr);
                r.button = 0x10;
                uint8_t buf[32];
                size_t n = encode_record(r, l, buf);
                ASSERT_EQ(n, l.bytes());
                s.insert(s.end(), buf, buf + n);
            }
            std::vector<Record> out;
            d.feed(s, 0, [&](const Record& r) { out.push_back(r); });
            ASSERT_EQ(out.size(), 3u) << format_name(f) << " mode " << mode;
            for (int i = 0; i < 3; ++i) {
                for (int k = 0; k < words_of(f); ++k)
                    EXPECT_EQ(out[i].w[k], int16_t((k * 4000 - 20000 + (i + 1) * 4) & ~3));
                EXPECT_EQ(out[i].addr, l.group ? i + 1 : 0);
                EXPECT_EQ(out[i].button, l.button ? 0x10 : 0);
            }
            EXPECT_EQ(d.stats().garbage_bytes, 2u);
        }
}

TEST(FobCodec, PhasingBitMidRecordRestartsThere) {
    Layout l{Format::PosQuat, true, false};
    Decoder d(l);
    Record r;
    r.n = 7;
    r.addr = 1;
    for (int k = 0; k < 7; ++k) r.w[k] = int16_t(k * 100);
    uint8_t a[15], b[15];
    encode_record(r, l, a);
    r.addr = 2;
    encode_record(r, l, b);
    std::vector<uint8_t> s(a, a + 6); // a truncated record (bytes lost)
    s.insert(s.end(), b, b + 15);
    std::vector<Record> out;
    d.feed(s, 0, [&](const Record& x) { out.push_back(x); });
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].addr, 2);
    EXPECT_EQ(d.stats().phase_errors, 1u);
}

TEST(FobCodec, GroupAddressOutOfRangeIsRejected) {
    Layout l{Format::Position, true, false};
    Decoder d(l, 14);
    Record r;
    r.n = 3;
    r.addr = 0x7F;
    uint8_t a[7];
    encode_record(r, l, a);
    int n = 0;
    d.feed(a, 0, [&](const Record&) { ++n; });
    EXPECT_EQ(n, 0);
    EXPECT_EQ(d.stats().bad_addr, 1u);
}

TEST(FobCodec, ParsesVrpnInitSequence) {
    // B, P 32 N, P 23 01, F1 ], F1 L 0C 00, O 24, O 02, O 06, @  (devices.md §1.9)
    std::vector<uint8_t> s{'B', 'P', 0x32, 2, 'P', 0x23, 1, 0xF1, ']', 0xF1, 'L', 0x0C, 0x00,
                           'O', 0x24, 'O', 0x02, 'O', 0x06, '@', 0xA0, 40, 'B'};
    CommandParser p;
    std::vector<Command> c;
    p.feed(s, [&](const Command& x) { c.push_back(x); });
    ASSERT_EQ(c.size(), 10u);
    EXPECT_EQ(c[0].op, 'B');
    EXPECT_EQ(c[1].op, 'P');
    EXPECT_EQ(c[1].n, 2);
    EXPECT_EQ(c[1].data[0], 0x32);
    EXPECT_EQ(c[3].addr, 1);
    EXPECT_EQ(c[3].op, ']');
    EXPECT_EQ(c[4].op, 'L');
    EXPECT_EQ(c[4].data[0], 0x0C);
    EXPECT_EQ(c[8].op, '@');
    EXPECT_EQ(c[9].addr, 40);
    EXPECT_EQ(examine_reply_len(0x24), 14);
    EXPECT_EQ(change_data_len(0x03), 2);
}

TEST(FobCodec, RandomBytesAreBoundedWork) {
    std::mt19937 rng(11);
    std::vector<uint8_t> junk(1 << 20);
    for (auto& b : junk) b = uint8_t(rng());
    Decoder d(Layout{Format::PosQuat, true, true});
    CommandParser p;
    size_t n = 0, c = 0;
    d.feed(junk, 0, [&](const Record& r) { ++n; EXPECT_GE(r.addr, 1); });
    p.feed(junk, [&](const Command& x) { ++c; EXPECT_LE(x.n, sizeof x.data); });
    EXPECT_EQ(d.stats().records, n);
    EXPECT_GT(c, 0u);
}

// VRPN's formula (devices.md §1.6), worked by hand: a 25 MHz unit counting
// 7578 measures every 4 * 7578 * 8/25 us + 0.3 ms = 9.99984 ms, 100.0016 Hz.
TEST(FobCodec, MeasurementRateFromCountAndCrystal) {
    EXPECT_NEAR(measurement_rate_hz(7578, 25), 100.0016, 1e-4);
    EXPECT_EQ(measurement_rate_count(100.0, 25), 7578);
    EXPECT_EQ(measurement_rate_hz(7578, 0), 0.0);
    for (int crystal : {20, 25, 32})
        for (double rate : {20.0, 50.0, 100.0, 112.9, 144.0})
            EXPECT_NEAR(measurement_rate_hz(measurement_rate_count(rate, crystal), crystal), rate, 0.02)
                << crystal << " MHz " << rate << " Hz";
}

// A unit reports -p for a receiver outside the set half-space (§1.8 bytes).
TEST(FobCodec, HemisphereMirrorsPositionsOutsideTheSetHalf) {
    auto apply = [](Hemisphere h, std::array<double, 3> p) {
        apply_hemisphere(h, p.data());
        return p;
    };
    using P = std::array<double, 3>;
    EXPECT_EQ(apply({0x00, 0}, {12, -1, 6}), (P{12, -1, 6}));    // forward, in front: as is
    EXPECT_EQ(apply({0x00, 0}, {-12, -1, 6}), (P{12, 1, -6}));   // forward, behind: mirrored
    EXPECT_EQ(apply({0x00, 1}, {12, -1, 6}), (P{-12, 1, -6}));   // aft
    EXPECT_EQ(apply({0x0C, 1}, {12, -1, 6}), (P{-12, 1, -6}));   // upper (-Z), receiver below
    EXPECT_EQ(apply({0x0C, 0}, {12, -1, 6}), (P{12, -1, 6}));    // lower (+Z)
    EXPECT_EQ(apply({0x06, 1}, {12, -1, 6}), (P{12, -1, 6}));    // left (-Y)
    EXPECT_EQ(apply({0x06, 0}, {12, -1, 6}), (P{-12, 1, -6}));   // right (+Y)
}

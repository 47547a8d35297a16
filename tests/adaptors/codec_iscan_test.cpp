// ISCAN codec: round trip, resync after garbage, a data word equal to the
// header, track loss, and bounded work on random bytes.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "iscan/codec.h"

using namespace fovea::iscan;

namespace {
std::vector<uint8_t> rec(std::vector<int16_t> w) {
    std::vector<uint8_t> b(record_bytes(w.size()));
    EXPECT_EQ(encode(w, b), b.size());
    return b;
}
std::vector<Record> decode_all(Decoder& d, const std::vector<uint8_t>& bytes, int64_t t = 0) {
    std::vector<Record> out;
    d.feed(bytes, t, [&](const Record& r) { out.push_back(r); });
    return out;
}
} // namespace

TEST(IscanCodec, EncodesHeaderAndLittleEndianWords) {
    auto b = rec({0x0102, -2});
    std::vector<uint8_t> want{0x44, 0x44, 0x02, 0x01, 0xFE, 0xFF};
    EXPECT_EQ(b, want);
}

TEST(IscanCodec, RoundTripsAStreamAfterConfirmation) {
    Decoder d(4);
    std::vector<uint8_t> s;
    for (int k = 0; k < 10; ++k) {
        auto r = rec({int16_t(k), int16_t(-k), int16_t(100 + k), 0x4444});
        s.insert(s.end(), r.begin(), r.end());
    }
    auto out = decode_all(d, s);
    // Once locked every record is emitted at once, except one whose last
    // byte is 0x44 (here the 0x4444 word): a record short a byte would end
    // so, with the next header's first byte. It waits for that header.
    ASSERT_EQ(out.size(), 9u);
    const uint8_t next[] = {0x44, 0x44};
    d.feed(next, 0, [&](const Record& r) { out.push_back(r); });
    ASSERT_EQ(out.size(), 10u);
    for (int k = 0; k < 10; ++k) {
        EXPECT_EQ(out[k].w[0], k);
        EXPECT_EQ(out[k].w[1], -k);
        EXPECT_EQ(out[k].w[3], 0x4444);
        EXPECT_TRUE(out[k].valid);
    }
    EXPECT_EQ(d.stats().garbage_bytes, 0u);
}

TEST(IscanCodec, HeaderValuedDataWordDoesNotFoolTheHunt) {
    // Garbage, then records whose words are all 0x4444: a naive parser locks
    // on a data word; record length + next header pins the true boundary.
    Decoder d(2);
    std::vector<uint8_t> s{0x13, 0x44};
    for (int k = 0; k < 4; ++k) {
        auto r = rec({0x4444, int16_t(k)});
        s.insert(s.end(), r.begin(), r.end());
    }
    auto out = decode_all(d, s);
    ASSERT_GE(out.size(), 3u);
    for (size_t i = 0; i < out.size(); ++i) {
        EXPECT_EQ(out[i].w[0], 0x4444);
        EXPECT_EQ(out[i].w[1], int(i + (4 - out.size())));
    }
}

TEST(IscanCodec, AllZeroWordsAreTrackLoss) {
    Decoder d(2);
    auto s = rec({0, 0});
    auto s2 = rec({5, 6});
    s.insert(s.end(), s2.begin(), s2.end());
    s.insert(s.end(), {0x44, 0x44});
    auto out = decode_all(d, s);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_FALSE(out[0].valid);
    EXPECT_TRUE(out[1].valid);
}

TEST(IscanCodec, TimingRuleLocksOnFirstBurstAndDropsShortRecords) {
    const int64_t gap = 2'000'000;
    Decoder d(2, gap);
    std::vector<Record> out;
    auto cb = [&](const Record& r) { out.push_back(r); };
    d.feed(std::vector<uint8_t>{0x01, 0x44, 0x02}, 0, cb); // garbage burst
    auto r1 = rec({1, 2});
    d.feed(r1, 4'000'000, cb);
    EXPECT_EQ(out.size(), 0u) << "alone in its burst, but the byte after it decides";
    auto r2 = rec({3, 4});
    r2.pop_back(); // the device dropped a byte
    d.feed(r2, 8'000'000, cb); // after a gap: r1 stood alone
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].w[1], 2);
    EXPECT_EQ(out[0].t_ns, 4'000'000);
    auto r3 = rec({5, 6});
    d.feed(r3, 12'000'000, cb);
    d.feed(rec({7, 8}), 16'000'000, cb);
    ASSERT_EQ(out.size(), 3u) << "the short record must not be emitted";
    EXPECT_EQ(out[1].w[0], 5);
    EXPECT_EQ(out[1].w[1], 6);
    EXPECT_EQ(out[2].w[0], 7);
    EXPECT_GE(d.stats().resyncs, 1u);
}

TEST(IscanCodec, ParsesWordLists) {
    std::vector<std::string> w;
    std::string err;
    ASSERT_TRUE(parse_word_list("pupil_h, pupil_v,cr_h,cr_v", w, &err));
    EXPECT_EQ(w.size(), 4u);
    EXPECT_EQ(w[1], "pupil_v");
    EXPECT_FALSE(parse_word_list("a,,b", w, &err));
    EXPECT_FALSE(parse_word_list("a;b", w, &err));
}

TEST(IscanCodec, RandomBytesAreBoundedWork) {
    std::mt19937 rng(7);
    std::vector<uint8_t> junk(1 << 20);
    for (auto& b : junk) b = uint8_t(rng() % 3 == 0 ? 0x44 : rng());
    Decoder d(6, 1000);
    size_t n = 0;
    int64_t t = 0;
    for (size_t off = 0; off < junk.size(); off += 97, t += 500)
        d.feed(std::span(junk).subspan(off, std::min<size_t>(97, junk.size() - off)), t,
               [&](const Record&) { ++n; });
    EXPECT_EQ(d.stats().records, n);
    EXPECT_GT(d.stats().garbage_bytes, junk.size() / 2);
}

TEST(IscanCodec, CoalescedReadsWithDroppedBytesNeverYieldACorruptRecord) {
    // The host fell behind: many records (some short a byte, some preceded by
    // garbage) arrive in one read, so timing cannot help; length + the next
    // header must.
    std::mt19937_64 rng(9);
    for (int64_t gap : {int64_t(0), int64_t(2'000'000)}) {
        Decoder d(6, gap);
        std::vector<uint8_t> s;
        int sent = 0;
        for (int k = 0; k < 5000; ++k) {
            if (k % 13 == 0)
                for (int g = 0; g < 16; ++g) s.push_back(uint8_t(rng()));
            auto r = rec({int16_t(500 + k % 50), 198, 36, int16_t(500 + k % 50), 198, 36});
            if (k % 25 == 0) r.erase(r.begin() + long(rng() % r.size()));
            else ++sent;
            s.insert(s.end(), r.begin(), r.end());
        }
        int good = 0, bad = 0;
        for (size_t off = 0; off < s.size(); off += 700)
            d.feed(std::span(s).subspan(off, std::min<size_t>(700, s.size() - off)), int64_t(off) * 1000000,
                   [&](const Record& r) { (r.w[1] == 198 && r.w[2] == 36 && r.w[5] == 36 ? good : bad)++; });
        EXPECT_EQ(bad, 0) << "gap " << gap;
        EXPECT_GT(good, sent * 8 / 10) << "gap " << gap;
    }
}

// A UART hands bytes over one by one: a record short a byte is completed by
// the next record's first 0x44, and a late read of its last byte hides the
// idle gap before that 0x44. Bytes here arrive 87 us apart (115200 baud),
// records every 4.17 ms (240 Hz), every 7th record short a byte, and the
// read after a short record is late by 0..3 ms: never a corrupt record.
TEST(IscanCodec, ByteWiseArrivalWithLateReadsNeverYieldsACorruptRecord) {
    std::mt19937_64 rng(3);
    Decoder d(6, 2'083'333);
    int good = 0, bad = 0, sent = 0;
    auto on = [&](const Record& r) { (r.w[1] == 198 && r.w[2] == 36 && r.w[5] == 36 ? good : bad)++; };
    int64_t last_read = 0;
    for (int k = 0; k < 3000; ++k) {
        auto r = rec({int16_t(500 + k % 50), 198, 36, int16_t(500 + k % 50), 198, 36});
        bool shorted = k % 7 == 3;
        if (shorted) r.erase(r.begin() + long(2 + rng() % (r.size() - 2)));
        else ++sent;
        int64_t t0 = int64_t(k) * 4'166'667;
        for (size_t i = 0; i < r.size(); ++i) {
            int64_t t = t0 + int64_t(i + 1) * 86'806;
            if (shorted && i + 1 == r.size()) t += int64_t(rng() % 3'000'000); // the late read
            t = std::max(t, last_read);
            last_read = t;
            d.feed(std::span(r).subspan(i, 1), t, on);
        }
    }
    EXPECT_EQ(bad, 0);
    EXPECT_GT(good, sent * 9 / 10);
}

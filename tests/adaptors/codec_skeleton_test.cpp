// The skeleton codec: the template driver's grammar, round trip, and the
// rules every codec follows for untrusted bytes (bad lines counted, never
// thrown; an overlong line dropped whole; a sane range for each number).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "skeleton/codec.h"

using fovea::skeleton::Decoder;
using fovea::skeleton::Sample;

namespace {

std::vector<Sample> feed(Decoder& d, const std::string& bytes, size_t chunk) {
    std::vector<Sample> out;
    for (size_t i = 0; i < bytes.size(); i += chunk) {
        const size_t n = std::min(chunk, bytes.size() - i);
        d.feed({reinterpret_cast<const uint8_t*>(bytes.data() + i), n}, [&](const Sample& s) { out.push_back(s); });
    }
    return out;
}

TEST(SkeletonCodec, EncodeThenDecodeGivesTheSampleInAnyChunking) {
    std::string wire;
    std::vector<Sample> sent;
    for (int i = 0; i < 50; ++i) {
        Sample s{1000 + 4000 * i, 100.25 + i, 200.5 - i, 3.125};
        sent.push_back(s);
        wire += fovea::skeleton::encode(s);
    }
    for (size_t chunk : {size_t(1), size_t(7), wire.size()}) {
        Decoder d;
        auto got = feed(d, wire, chunk);
        ASSERT_EQ(got.size(), sent.size()) << "chunk " << chunk;
        for (size_t i = 0; i < got.size(); ++i) {
            EXPECT_EQ(got[i].device_us, sent[i].device_us);
            EXPECT_DOUBLE_EQ(got[i].x_px, sent[i].x_px);
            EXPECT_DOUBLE_EQ(got[i].y_px, sent[i].y_px);
            EXPECT_DOUBLE_EQ(got[i].pupil_mm, sent[i].pupil_mm);
        }
        EXPECT_EQ(d.bad(), 0u);
    }
}

TEST(SkeletonCodec, BadLinesAreCountedWithAReasonAndGoodOnesAroundThemSurvive) {
    const std::pair<const char*, const char*> bad[] = {
        {"H 1 2 3 4", "not a gaze line"}, {"G x 2 3 4", "bad device time"}, {"G 1 2 3", "bad pupil"},
        {"G 1 nan 3 4", "gaze not finite"},      {"G 1 2e9 3 4", "gaze out of range"}, {"G 1 2 3 -1", "pupil out of range"},
        {"G 1 2 3 4 5", "extra fields"},
    };
    for (auto [line, why] : bad) {
        Sample s;
        std::string reason;
        EXPECT_FALSE(fovea::skeleton::parse_line(line, s, &reason)) << line;
        EXPECT_NE(reason.find(why), std::string::npos) << line << " -> " << reason;
    }
    Decoder d;
    std::string wire = "G 1 10 20 3\n" + std::string(500, 'G') + "\nG 1 2 3\nG 2 11 21 3\r\n";
    auto got = feed(d, wire, 3);
    ASSERT_EQ(got.size(), 2u); // the overlong line and the short one are dropped whole
    EXPECT_EQ(got[1].device_us, 2);
    EXPECT_EQ(d.bad(), 2u);
}

TEST(SkeletonCodec, OkAnswerIsSeenAndIsNoSample) {
    Decoder d;
    auto got = feed(d, "OK\nG 5 1 2 3\n", 64);
    EXPECT_TRUE(d.saw_ok());
    EXPECT_EQ(got.size(), 1u);
}

} // namespace

// Regression test of the event detector on the hand-labelled Andersson et
// al. (2017) recordings (GPL-3.0 data read from ../shared, never copied):
// the image-set kappa targets of the issue, pooled as Andersson et al. did.
// fovea-bench-events reports the full table; this only guards the targets.
#include <gtest/gtest.h>

#include <filesystem>

#include "andersson_data.h"
#include "event_scoring.h"
#include "event_detector.h"

namespace {

const std::string kData = std::string(FOVEA_SHARED_DIR) + "/data/andersson2017";

struct Labels : fovea::EventSink {
    std::vector<uint8_t> l;
    void on_sample(const fovea::LabelledSample& s) override { l[s.index] = uint8_t(s.label); }
};

TEST(EventDetectorAndersson, ImageKappaTargets) {
    if (!std::filesystem::is_directory(kData + "/img")) GTEST_SKIP() << "labelled data absent: " << kData;
    fovea::bench::KappaCounts k[6];
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(kData + "/img")) {
        if (e.path().extension() != ".tsv") continue;
        const auto r = fovea::bench::load_recording(e.path());
        ++files;
        fovea::EventDetectorParams p;
        p.geometry = r.geo;
        p.rate_hz = r.fs;
        fovea::EventDetector d(p);
        Labels sink;
        sink.l.assign(r.t.size(), 0);
        for (size_t i = 0; i < r.t.size(); ++i)
            d.push(int64_t(std::llround(r.t[i] * 1e9)), r.x[i], r.y[i], std::isfinite(r.x[i]) && std::isfinite(r.y[i]), sink);
        d.flush(sink);
        for (size_t i = 0; i < r.t.size(); ++i)
            for (int c = 1; c <= 5; ++c) {
                k[c].add(sink.l[i] == c, r.mn[i] == c);
                k[c].add(sink.l[i] == c, r.ra[i] == c);
            }
    }
    ASSERT_GT(files, 0u);
    // The floors (the previous release's in-sample kappa).
    EXPECT_GE(k[1].kappa(), 0.787) << "fixation";
    EXPECT_GE(k[2].kappa(), 0.874) << "saccade";
    EXPECT_GE(k[3].kappa(), 0.690) << "PSO";
    RecordProperty("kappa_fixation", std::to_string(k[1].kappa()));
    RecordProperty("kappa_saccade", std::to_string(k[2].kappa()));
    RecordProperty("kappa_pso", std::to_string(k[3].kappa()));
}

} // namespace

namespace {

// The moving-stimulus setting on the dots and video recordings: pursuit and
// fixation above REMoDNaV 1.1.1's kappa on the same data (dots .51 / .40,
// video .49 / .45; docs/accuracy.md §4), pooled per stimulus type.
TEST(EventDetectorAndersson, MovingPresetSeparatesPursuitFromFixation) {
    if (!std::filesystem::is_directory(kData + "/dots")) GTEST_SKIP() << "labelled data absent: " << kData;
    for (const char* stim : {"dots", "video"}) {
        fovea::bench::KappaCounts k[6];
        for (const auto& e : std::filesystem::directory_iterator(kData + "/" + stim)) {
            if (e.path().extension() != ".tsv") continue;
            const auto r = fovea::bench::load_recording(e.path());
            fovea::EventDetectorParams p = fovea::EventDetectorParams::moving_stimuli();
            p.geometry = r.geo;
            p.rate_hz = r.fs;
            fovea::EventDetector d(p);
            Labels sink;
            sink.l.assign(r.t.size(), 0);
            for (size_t i = 0; i < r.t.size(); ++i)
                d.push(int64_t(std::llround(r.t[i] * 1e9)), r.x[i], r.y[i], std::isfinite(r.x[i]) && std::isfinite(r.y[i]), sink);
            d.flush(sink);
            for (size_t i = 0; i < r.t.size(); ++i)
                for (int c : {1, 4}) {
                    k[c].add(sink.l[i] == c, r.mn[i] == c);
                    k[c].add(sink.l[i] == c, r.ra[i] == c);
                }
        }
        const double rem_pursuit = std::string(stim) == "dots" ? 0.51 : 0.49;
        const double rem_fixation = std::string(stim) == "dots" ? 0.40 : 0.45;
        EXPECT_GT(k[4].kappa(), rem_pursuit) << stim << " pursuit";
        EXPECT_GT(k[1].kappa(), rem_fixation) << stim << " fixation";
    }
}

// Event matching (Hooge et al. 2018's overlap rule) on a hand-made case.
TEST(EventScoring, MatchesOverlappingEventsOnce) {
    //                            0  1  2  3  4  5  6  7  8  9
    const std::vector<uint8_t> hum = {1, 1, 1, 2, 2, 1, 1, 1, 1, 1};
    const std::vector<uint8_t> alg = {1, 1, 2, 2, 1, 1, 2, 1, 1, 1};
    const auto fix = fovea::bench::match_events(alg, hum, 1, 500);
    // Human fixations [0,3) and [5,10); detected [0,2), [4,6), [7,10): the
    // first human one matches [0,2), the second the earliest overlapping [4,6).
    EXPECT_EQ(fix.human, 2);
    EXPECT_EQ(fix.detected, 3);
    EXPECT_EQ(fix.tp, 2);
    EXPECT_NEAR(fix.f1(), 0.8, 1e-12);
    ASSERT_EQ(fix.onset_ms.size(), 2u);
    EXPECT_EQ(fix.onset_ms[0], 0);
    EXPECT_EQ(fix.offset_ms[0], -2); // [0,2) vs [0,3): one sample early at 500 Hz
    EXPECT_EQ(fix.onset_ms[1], -2);
    const auto sac = fovea::bench::match_events(alg, hum, 2, 500);
    EXPECT_EQ(sac.tp, 1); // [2,4) overlaps [3,5); [6,7) overlaps nothing
    EXPECT_EQ(sac.detected, 2);
}

} // namespace

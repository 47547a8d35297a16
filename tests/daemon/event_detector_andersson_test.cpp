// Regression test of the event detector on the hand-labelled Andersson et
// al. (2017) recordings (GPL-3.0 data read from ../shared, never copied):
// the image-set kappa targets of the issue, pooled as Andersson et al. did.
// fovea-bench-events reports the full table; this only guards the targets.
#include <gtest/gtest.h>

#include <filesystem>

#include "andersson_data.h"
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
    EXPECT_GE(k[1].kappa(), 0.70) << "fixation";
    EXPECT_GE(k[2].kappa(), 0.85) << "saccade";
    EXPECT_GE(k[3].kappa(), 0.65) << "PSO";
    RecordProperty("kappa_fixation", std::to_string(k[1].kappa()));
    RecordProperty("kappa_saccade", std::to_string(k[2].kappa()));
    RecordProperty("kappa_pso", std::to_string(k[3].kappa()));
}

} // namespace

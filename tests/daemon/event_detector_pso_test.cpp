// The saccade/PSO boundary and the fixation-merge rule of the event detector
// against constructed signals whose truth is known by construction: a
// minimum-jerk saccade, then a post-saccadic wobble (one backward lobe), then
// stillness; a saccade that goes on faster inside its PSO window; and the
// output invariant of the merge rule on the observer model.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "event_detector.h"
#include "observer.h"

namespace {

using fovea::EyeClass;

struct Labels : fovea::EventSink {
    std::vector<EyeClass> l;
    void on_sample(const fovea::LabelledSample& s) override {
        if (l.size() <= s.index) l.resize(s.index + 1, EyeClass::None);
        l[s.index] = s.label;
    }
};

double min_jerk(double tau) { // 0..1 over 0..1
    tau = std::clamp(tau, 0.0, 1.0);
    return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

// Horizontal trace in degrees at 500 Hz, fed through the default detector.
std::vector<EyeClass> label_trace(const std::vector<double>& x_deg) {
    fovea::EventDetectorParams p;
    fovea::EventDetector det(p);
    Labels sink;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0, 0.01); // a quiet tracker: thresholds sit at their floors
    for (size_t i = 0; i < x_deg.size(); ++i)
        det.push(int64_t(i) * 2'000'000, p.geometry.x_px(x_deg[i] + noise(rng)), p.geometry.y_px(noise(rng)), true, sink);
    det.flush(sink);
    return sink.l;
}

struct Run {
    EyeClass c;
    size_t a, b; // [a, b)
};

std::vector<Run> runs(const std::vector<EyeClass>& l, size_t from, size_t to) {
    std::vector<Run> out;
    for (size_t i = from; i < to && i < l.size();) {
        size_t j = i;
        while (j < to && j < l.size() && l[j] == l[i]) ++j;
        out.push_back({l[i], i, j});
        i = j;
    }
    return out;
}

TEST(EventDetectorPso, WobbleAfterSaccadeIsOnePsoFromArrivalToRest) {
    // 2 s still, a 10 deg saccade (43 ms, the main sequence), a 24 ms wobble
    // whose first lobe runs back 0.5 deg and returns, then 1 s still.
    const int still = 1000, sac = 22, pso = 12;
    std::vector<double> x;
    for (int i = 0; i < still; ++i) x.push_back(0);
    for (int i = 1; i <= sac; ++i) x.push_back(10 * min_jerk(double(i) / sac));
    for (int i = 1; i <= pso; ++i) x.push_back(10 - 0.5 * 0.5 * (1 - std::cos(2 * M_PI * i / pso)));
    for (int i = 0; i < 500; ++i) x.push_back(10);
    const auto l = label_trace(x);
    const size_t sac_end = still + sac - 1; // last saccade sample (its furthest point)
    const auto r = runs(l, still - 20, still + sac + pso + 40);
    // fixation, saccade, PSO, fixation: nothing else.
    ASSERT_EQ(r.size(), 4u);
    EXPECT_EQ(r[0].c, EyeClass::Fixation);
    ASSERT_EQ(r[1].c, EyeClass::Saccade);
    ASSERT_EQ(r[2].c, EyeClass::Pso);
    EXPECT_EQ(r[3].c, EyeClass::Fixation);
    // The saccade starts within two samples of its true onset (its first
    // samples are slower than any threshold) and ends within two of its end
    // (its last ones too); the PSO follows it at once and lasts until the
    // wobble has come to rest, to within one sample.
    EXPECT_NEAR(double(r[1].a), double(still), 2);
    EXPECT_NEAR(double(r[1].b - 1), double(sac_end), 2);
    EXPECT_EQ(r[2].a, r[1].b);
    EXPECT_NEAR(double(r[2].b - 1), double(sac_end + pso), 1);
}

TEST(EventDetectorPso, FasterMotionInThePsoWindowContinuesTheSaccade) {
    // A 1.5 deg step that stops with a small backward wobble, then 8 ms
    // later a much faster 8 deg movement in another direction: no wobble is
    // faster than the saccade it follows, so this is one saccade that went
    // on, not a saccade, a PSO and a fixation.
    fovea::EventDetectorParams p;
    fovea::EventDetector det(p);
    Labels sink;
    std::vector<std::pair<double, double>> xy;
    const int still = 1000;
    for (int i = 0; i < still; ++i) xy.push_back({0, 0});
    for (int i = 1; i <= 8; ++i) xy.push_back({1.5 * min_jerk(i / 8.0), 0});           // ~280 deg/s peak
    for (int i = 1; i <= 4; ++i) xy.push_back({1.5 - 0.1 * std::sin(M_PI * i / 4), 0}); // backward lobe
    for (int i = 1; i <= 18; ++i) xy.push_back({1.5, 8 * min_jerk(i / 18.0)});           // ~830 deg/s peak
    for (int i = 0; i < 500; ++i) xy.push_back({1.5, 8});
    std::mt19937_64 rng(4);
    std::normal_distribution<double> noise(0, 0.01);
    for (size_t i = 0; i < xy.size(); ++i)
        det.push(int64_t(i) * 2'000'000, p.geometry.x_px(xy[i].first + noise(rng)),
                 p.geometry.y_px(xy[i].second + noise(rng)), true, sink);
    det.flush(sink);
    const size_t last = still + 8 + 4 + 18 - 1; // the movement's last sample
    const auto r = runs(sink.l, still - 20, last + 100);
    for (auto& q : r) std::printf("run %d [%zu, %zu)\n", int(q.c), q.a, q.b);
    ASSERT_GE(r.size(), 3u);
    EXPECT_EQ(r[0].c, EyeClass::Fixation);
    ASSERT_EQ(r[1].c, EyeClass::Saccade);
    EXPECT_NEAR(double(r[1].a), double(still), 2);
    EXPECT_NEAR(double(r[1].b - 1), double(last), 2) << "the movement was split";
}

TEST(EventDetectorPso, NoShortPursuitFragmentBetweenFixations) {
    // The observer model with pursuit and noisy fixations: every pursuit run
    // between two fixations lasts at least the merge window (the look-ahead
    // left after the forward windows, 7 samples at the defaults), and
    // fixations are not split more often than the truth has them.
    fovea::sim::ObserverParams op;
    op.seed = 21;
    op.pursuit_prob = 0.3;
    op.fixation_mean_ms = 500;
    fovea::sim::Observer obs(op);
    fovea::EventDetectorParams dp;
    dp.geometry = {op.screen.width_px, op.screen.height_px, op.screen.width_m, op.screen.height_m, op.screen.distance_m};
    dp.eye = fovea::EventDetectorParams::Eye::Left;
    dp.blink_pre_ms = dp.blink_post_ms = 4;
    fovea::EventDetector det(dp);
    Labels sink;
    std::mt19937_64 rng(21);
    std::normal_distribution<double> n(0, 0.15 / op.screen.deg_per_px());
    size_t truth_fix = 0;
    uint8_t prev = 255;
    for (int i = 0; i < 60 * 500; ++i) {
        const int64_t t = int64_t(i) * 2'000'000;
        const auto& tr = obs.at(t);
        if (tr.label == fovea::sim::Label::Fixation && uint8_t(tr.label) != prev) ++truth_fix;
        prev = uint8_t(tr.label);
        det.push(t, tr.eye[0].x_px + n(rng), tr.eye[0].y_px + n(rng), tr.eye[0].open, sink);
    }
    det.flush(sink);
    const auto r = runs(sink.l, 0, sink.l.size());
    size_t fix = 0;
    for (size_t i = 0; i < r.size(); ++i) {
        fix += r[i].c == EyeClass::Fixation;
        if (r[i].c == EyeClass::Pursuit && i > 0 && i + 1 < r.size() && r[i - 1].c == EyeClass::Fixation &&
            r[i + 1].c == EyeClass::Fixation) {
            EXPECT_GE(r[i].b - r[i].a, 7u) << "pursuit fragment at sample " << r[i].a;
        }
    }
    ASSERT_GT(truth_fix, 20u);
    EXPECT_LT(double(fix), 1.3 * double(truth_fix)) << fix << " fixation events for " << truth_fix << " true ones";
    RecordProperty("fixation_events", std::to_string(fix));
    RecordProperty("true_fixations", std::to_string(truth_fix));
}

} // namespace

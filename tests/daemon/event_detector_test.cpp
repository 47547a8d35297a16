// Event detector against the observer model's ground truth, plus its
// invariants under bad input (nothing non-finite in a valid field, bounded
// recovery, bit-identical replay).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "event_detector.h"
#include "observer.h"

namespace {

using fovea::EyeClass;

struct Rec : fovea::EventSink {
    std::vector<fovea::LabelledSample> samples;
    std::vector<fovea_event> events;
    void on_sample(const fovea::LabelledSample& s) override { samples.push_back(s); }
    void on_event(const fovea_event& e) override { events.push_back(e); }
};

struct ObsRun {
    std::vector<uint8_t> truth;
    Rec rec;
    size_t truth_saccades = 0;
};

ObsRun run_observer(double seconds, double noise_deg, uint64_t seed, double pursuit_prob = 0) {
    fovea::sim::ObserverParams p;
    p.seed = seed;
    p.pursuit_prob = pursuit_prob;
    // Pursuit needs >= 150 ms of sustained motion to be called (the first
    // part of each is labelled fixation by design): give the segments the length
    // of real pursuit episodes (~400 ms, Andersson et al.'s dots).
    if (pursuit_prob > 0) p.fixation_mean_ms = 500;
    fovea::sim::Observer obs(p);
    fovea::EventDetectorParams dp;
    dp.geometry = {p.screen.width_px, p.screen.height_px, p.screen.width_m, p.screen.height_m, p.screen.distance_m};
    dp.eye = fovea::EventDetectorParams::Eye::Left;
    // The model's blinks are clean signal loss without the lid artefacts the
    // default margins are sized for (real SMI data), so use small margins.
    dp.blink_pre_ms = dp.blink_post_ms = 4;
    fovea::EventDetector det(dp);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, noise_deg / p.screen.deg_per_px());
    ObsRun r;
    const int N = int(seconds * 500);
    uint8_t prev = 0;
    for (int i = 0; i < N; ++i) {
        const int64_t t = int64_t(i) * 2'000'000;
        const auto& tr = obs.at(t);
        r.truth.push_back(uint8_t(tr.label));
        if (tr.label == fovea::sim::Label::Saccade && prev != uint8_t(tr.label)) ++r.truth_saccades;
        prev = uint8_t(tr.label);
        det.push(t, tr.eye[0].x_px + n(rng), tr.eye[0].y_px + n(rng), tr.eye[0].open, r.rec);
    }
    det.flush(r.rec);
    return r;
}

double kappa(const std::vector<uint8_t>& truth, const std::vector<fovea::LabelledSample>& s, EyeClass c) {
    double n = 0, a = 0, b = 0, ab = 0;
    for (size_t i = 0; i < truth.size() && i < s.size(); ++i) {
        const bool x = s[i].label == c, y = truth[i] == uint8_t(c);
        n += 1; a += x; b += y; ab += x && y;
    }
    const double po = (n - a - b + 2 * ab) / n, pe = (a / n) * (b / n) + (1 - a / n) * (1 - b / n);
    return (po - pe) / (1 - pe);
}

TEST(EventDetector, RecoversObserverTruth) {
    const ObsRun r = run_observer(30, 0.05, 11);
    ASSERT_EQ(r.rec.samples.size(), r.truth.size());
    for (size_t i = 0; i < r.rec.samples.size(); ++i) ASSERT_EQ(r.rec.samples[i].index, i);
    EXPECT_GT(kappa(r.truth, r.rec.samples, EyeClass::Saccade), 0.85);
    // 0.80, not 0.85: the cross-validated pursuit rule (a lower threshold
    // over long windows) calls ~3 % of the model's fixation samples pursuit.
    EXPECT_GT(kappa(r.truth, r.rec.samples, EyeClass::Fixation), 0.80);
    EXPECT_GT(kappa(r.truth, r.rec.samples, EyeClass::Blink), 0.8);
    EXPECT_GT(kappa(r.truth, r.rec.samples, EyeClass::Pso), 0.3); // the model's PSO is a small wobble
    // Saccade events: count and amplitude against the truth.
    size_t sacc = 0;
    for (const auto& e : r.rec.events)
        if (e.event_type == FOVEA_EVENT_SACCADE && e.phase == FOVEA_PHASE_OFFSET) {
            ++sacc;
            EXPECT_GT(e.peak_velocity_dps, 30);
            EXPECT_GT(e.duration_ms, 5);
            EXPECT_LT(e.duration_ms, 120);
        }
    EXPECT_NEAR(double(sacc), double(r.truth_saccades), 0.1 * r.truth_saccades + 2);
}

TEST(EventDetector, SeparatesPursuitFromFixationOnTheModel) {
    // Half the inter-saccade segments are pursuit at 5-20 deg/s.
    const ObsRun r = run_observer(60, 0.05, 13, 0.5);
    const double kp = kappa(r.truth, r.rec.samples, EyeClass::Pursuit);
    const double kf = kappa(r.truth, r.rec.samples, EyeClass::Fixation);
    EXPECT_GT(kp, 0.7);
    EXPECT_GT(kf, 0.7);
    EXPECT_GT(kappa(r.truth, r.rec.samples, EyeClass::Saccade), 0.8);
    RecordProperty("kappa_pursuit", std::to_string(kp));
    RecordProperty("kappa_fixation", std::to_string(kf));
}

TEST(EventDetector, EventsPairAndCarryFields) {
    const ObsRun r = run_observer(10, 0.05, 5);
    // 10 s of the model: dozens of fixations and saccades, each an onset then an offset.
    ASSERT_GT(r.rec.events.size(), 20u);
    int open = 0, fixations = 0, saccades = 0;
    fovea_event onset{};
    for (const auto& e : r.rec.events) {
        ASSERT_EQ(e.h.type, FOVEA_REC_EVENT);
        if (e.phase == FOVEA_PHASE_ONSET) {
            EXPECT_EQ(open, 0);
            ++open;
            EXPECT_EQ(e.offset_ns, FOVEA_TIME_NONE);
            onset = e;
        } else {
            EXPECT_EQ(open, 1);
            --open;
            EXPECT_EQ(e.event_type, onset.event_type) << "an offset closes the event its onset opened";
            EXPECT_EQ(e.onset_ns, onset.onset_ns);
            fixations += e.event_type == FOVEA_EVENT_FIXATION;
            saccades += e.event_type == FOVEA_EVENT_SACCADE;
            EXPECT_GE(e.offset_ns, e.onset_ns);
            EXPECT_TRUE(std::isfinite(e.duration_ms));
            if (e.event_type == FOVEA_EVENT_FIXATION) {
                EXPECT_TRUE(std::isfinite(e.centroid_x_px));
                EXPECT_TRUE(std::isfinite(e.amplitude_deg));
            }
        }
    }
    EXPECT_EQ(open, 0) << "flush closes the last event";
    EXPECT_GT(fixations, 5);
    EXPECT_GT(saccades, 5);
}

TEST(EventDetector, AdversarialInputNeverPublishesNonFinite) {
    fovea::EventDetector det;
    Rec rec;
    std::mt19937_64 rng(2);
    std::uniform_int_distribution<int> pick(0, 9);
    const double bad[] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, 5e-324, 0, 1e7};
    int64_t t = 0;
    for (int i = 0; i < 20000; ++i) {
        const int k = pick(rng);
        t += k == 0 ? 0 : k == 1 ? -5'000'000 : k == 2 ? 3'000'000'000 : 2'000'000;
        const double x = k == 3 ? bad[i % 8] : 960 + 50 * std::sin(i * 0.01);
        const double y = k == 4 ? bad[(i + 3) % 8] : 540;
        det.push(t, x, y, k != 5, rec);
    }
    det.flush(rec);
    for (const auto& s : rec.samples)
        if (s.label != EyeClass::None && s.label != EyeClass::Blink) {
            ASSERT_TRUE(std::isfinite(s.x_deg));
        }
    for (const auto& e : rec.events) {
        ASSERT_TRUE(std::isfinite(e.duration_ms) || e.phase == FOVEA_PHASE_ONSET);
        if (e.phase == FOVEA_PHASE_OFFSET && e.event_type == FOVEA_EVENT_FIXATION) {
            ASSERT_TRUE(std::isfinite(e.centroid_x_px));
            ASSERT_TRUE(std::isfinite(e.amplitude_deg));
        }
        ASSERT_FALSE(std::isinf(e.amplitude_deg));
        ASSERT_FALSE(std::isinf(e.peak_velocity_dps));
    }
    EXPECT_TRUE(std::isfinite(det.onset_threshold_dps()));
    EXPECT_TRUE(std::isfinite(det.peak_threshold_dps()));
}

TEST(EventDetector, RecoversWithinDelayAfterGarbage) {
    fovea::EventDetector det;
    Rec rec;
    int64_t t = 0;
    for (int i = 0; i < 2000; ++i, t += 2'000'000) det.push(t, 960, 540, true, rec);
    for (int i = 0; i < 50; ++i, t += 2'000'000) det.push(t, NAN, INFINITY, true, rec);
    const size_t first_good = rec.samples.size() + det.delay_samples();
    for (int i = 0; i < 2000; ++i, t += 2'000'000) det.push(t, 960 + 0.01 * (i % 3), 540, true, rec);
    det.flush(rec);
    // Documented bound: fixation labels return within delay + blink margin.
    const size_t bound = 2050 + size_t(det.delay_samples()) + 60 + 5;
    ASSERT_GT(rec.samples.size(), bound);
    for (size_t i = bound; i < rec.samples.size(); ++i) ASSERT_EQ(rec.samples[i].label, EyeClass::Fixation) << i;
    (void)first_good;
}

TEST(EventDetector, ReplayIsBitIdentical) {
    const ObsRun a = run_observer(5, 0.1, 9), b = run_observer(5, 0.1, 9);
    ASSERT_EQ(a.rec.events.size(), b.rec.events.size());
    ASSERT_EQ(0, std::memcmp(a.rec.events.data(), b.rec.events.data(), a.rec.events.size() * sizeof(fovea_event)));
    for (size_t i = 0; i < a.rec.samples.size(); ++i) ASSERT_EQ(a.rec.samples[i].label, b.rec.samples[i].label);
}

} // namespace

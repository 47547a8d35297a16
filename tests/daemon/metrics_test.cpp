// Metrics: IPA/LHIPA against the reference listing (PyWavelets), and the
// metrics validated on observer scenes whose truth differs: reading vs free
// scanning (concentration, K) and a pupil load manipulation (IPA, LHIPA).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "event_detector.h"
#include "metrics.h"
#include "observer.h"
#include "pupil_load.h"
#include "wavelet.h"

namespace {

std::vector<double> ref_signal(size_t n) {
    std::vector<double> x(n);
    for (size_t i = 0; i < n; ++i)
        x[i] = 3.5 + 0.2 * std::sin(0.05 * double(i)) + 0.02 * std::sin(0.37 * double((i * i) % 1000)) +
               0.3 * double(i % 97 < 3) + 0.15 * double(i % 41 == 0);
    return x;
}

TEST(PupilLoad, MatchesReferenceListing) {
    // Expected values: Duchowski et al.'s listings run with PyWavelets 1.8.0 on
    // the same signal (x[i] above, 62.5 Hz, duration (n-1)/62.5 s).
    fovea::PupilLoad pl(2048);
    const struct { size_t n; double ipa, lhipa; } ref[] = {{625, 0.40064102564102566, 5.308493589743589},
                                                          {1000, 0.37537537537537535, 5.505505505505505}};
    for (const auto& r : ref) {
        const auto x = ref_signal(r.n);
        const double dur = double(r.n - 1) / 62.5;
        EXPECT_NEAR(pl.ipa(x.data(), r.n, dur), r.ipa, 1e-12) << r.n;
        EXPECT_NEAR(pl.lhipa(x.data(), r.n, dur), r.lhipa, 1e-12) << r.n;
    }
}

TEST(PupilLoad, DwtMatchesPyWavelets) {
    std::vector<double> x(101), o(101);
    for (size_t i = 0; i < 101; ++i) x[i] = std::sin(0.3 * double(i)) + 0.1 * std::sin(double(i * i));
    // pywt.dwt(x, 'sym16', 'per') for the odd length 101 (extension by the last sample).
    ASSERT_EQ(fovea::dwt_per(x.data(), 101, true, o.data()), 51u);
    EXPECT_NEAR(o[0], 0.08733211, 1e-8);
    EXPECT_NEAR(o[50], -0.3781513074243121, 1e-12);
    ASSERT_EQ(fovea::dwt_per(x.data(), 101, false, o.data()), 51u);
    EXPECT_NEAR(o[50], -1.5751107443757788, 1e-12);
}

TEST(PupilLoad, ConstantAndBadInputAreGuarded) {
    fovea::PupilLoad pl(1024);
    std::vector<double> c(512, 3.0);
    EXPECT_TRUE(std::isfinite(pl.lhipa(c.data(), c.size(), 8.0))); // zero detail: guarded division
    EXPECT_TRUE(std::isfinite(pl.ipa(c.data(), c.size(), 8.0)));
    c[10] = NAN;
    EXPECT_TRUE(std::isnan(pl.ipa(c.data(), c.size(), 8.0)));
    EXPECT_TRUE(std::isnan(pl.ipa(c.data(), 10, 8.0)));   // too short
    EXPECT_TRUE(std::isnan(pl.ipa(c.data(), 512, 0.0)));  // zero duration
}

struct SceneResult { double concentration = 0, k = 0, ipa = 0, lhipa = 0; int n = 0; };

SceneResult run_scene(fovea::sim::ObserverParams::Scene scene, double load, const fovea::KBaseline* kb,
                      fovea::KBaseline* stats_out = nullptr, double seconds = 120) {
    fovea::sim::ObserverParams op;
    op.seed = 21;
    op.scene = scene;
    op.pupil_load = load;
    fovea::sim::Observer obs(op);
    fovea::EventDetectorParams dp;
    dp.geometry = {op.screen.width_px, op.screen.height_px, op.screen.width_m, op.screen.height_m, op.screen.distance_m};
    dp.eye = fovea::EventDetectorParams::Eye::Left;
    dp.blink_pre_ms = dp.blink_post_ms = 4;
    fovea::EventDetector det(dp);
    fovea::Metrics m;
    if (kb) m.set_k_baseline(*kb);
    struct Sink : fovea::EventSink {
        fovea::Metrics* m;
        const fovea::sim::Observer* obs;
        std::vector<double>* pupil; // truth pupil by sample index
        void on_event(const fovea_event& e) override { m->on_event(e); }
        void on_sample(const fovea::LabelledSample& s) override {
            const double p = (*pupil)[s.index];
            m->on_gaze(s.t_ns, s.x_deg, s.y_deg, std::isfinite(s.x_deg), p, p > 0);
        }
    } sink;
    std::vector<double> pupil;
    sink.m = &m;
    sink.pupil = &pupil;
    SceneResult r;
    for (int i = 0; i < int(seconds * 500); ++i) {
        const int64_t t = int64_t(i) * 2'000'000;
        const auto& tr = obs.at(t);
        pupil.push_back(tr.eye[0].open ? tr.eye[0].pupil_mm : 0.0);
        det.push(t, tr.eye[0].x_px, tr.eye[0].y_px, tr.eye[0].open, sink);
        fovea_metrics out;
        if (i > 20 * 500 && m.poll(t, out) && (out.valid & FOVEA_MET_IPA) && (out.valid & FOVEA_MET_CONCENTRATION)) {
            r.concentration += out.concentration;
            r.k += (out.valid & FOVEA_MET_COEFFICIENT_K) ? out.coefficient_k : 0;
            r.ipa += out.ipa_hz;
            r.lhipa += out.lhipa;
            ++r.n;
        }
    }
    if (stats_out) *stats_out = m.session_k_stats();
    if (r.n) {
        r.concentration /= r.n;
        r.k /= r.n;
        r.ipa /= r.n;
        r.lhipa /= r.n;
    }
    return r;
}

TEST(Metrics, ReadingIsMoreConcentratedAndFocalThanFreeScanning) {
    using Scene = fovea::sim::ObserverParams::Scene;
    // Per-user baseline: K's mu/sigma from a session that mixes both scenes.
    fovea::KBaseline a, b;
    run_scene(Scene::Free, 0, nullptr, &a, 60);
    run_scene(Scene::Reading, 0, nullptr, &b, 60);
    fovea::KBaseline base{(a.mu_d_ms + b.mu_d_ms) / 2, std::max(a.sd_d_ms, b.sd_d_ms), (a.mu_a_deg + b.mu_a_deg) / 2,
                          std::max(a.sd_a_deg, b.sd_a_deg)};
    const SceneResult free = run_scene(Scene::Free, 0, &base);
    const SceneResult read = run_scene(Scene::Reading, 0, &base);
    ASSERT_GT(free.n, 100);
    ASSERT_GT(read.n, 100);
    EXPECT_GT(read.concentration, free.concentration + 0.1);
    EXPECT_GT(read.k, 0.0);  // focal
    EXPECT_LT(free.k, 0.0);  // ambient
    RecordProperty("concentration_free", std::to_string(free.concentration));
    RecordProperty("concentration_reading", std::to_string(read.concentration));
}

TEST(Metrics, PupilLoadRaisesIpaAndLowersLhipa) {
    using Scene = fovea::sim::ObserverParams::Scene;
    const SceneResult low = run_scene(Scene::Free, 0, nullptr), high = run_scene(Scene::Free, 1, nullptr);
    EXPECT_GT(high.ipa, low.ipa * 1.2);
    EXPECT_LT(high.lhipa, low.lhipa);
    RecordProperty("ipa_low", std::to_string(low.ipa));
    RecordProperty("ipa_high", std::to_string(high.ipa));
    RecordProperty("lhipa_low", std::to_string(low.lhipa));
    RecordProperty("lhipa_high", std::to_string(high.lhipa));
}

} // namespace

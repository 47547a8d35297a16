// Calibration recovers the emulator's true raw->screen mapping (the
// observer's pupil-CR model) from noisy fixations; validation measures
// accuracy and precision as Holmqvist et al. (2012) define them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stages/calibration.h"
#include "raw_measure.h"

namespace {

const fovea::ViewGeometry kGeo{}; // 1920x1080 px, 0.53x0.30 m at 0.65 m

struct Emu {
    fovea::sim::RawMeasureModel model;
    std::mt19937_64 rng{42};
    double noise_deg = 0.2;
    // Fixate (x_px, y_px) for n samples at 500 Hz: raw measure with gaze noise.
    fovea::TargetSampler fixate(int eye, double x_px, double y_px, int n, bool as_gaze, const fovea::PolyMap* map) {
        std::normal_distribution<double> g(0, noise_deg);
        fovea::TargetSampler s(300);
        s.begin(x_px, y_px, 0);
        for (int i = 0; i < n; ++i) {
            const double xd = kGeo.x_deg(x_px) + g(rng), yd = kGeo.y_deg(y_px) + g(rng);
            double rx, ry;
            model.raw(eye, xd, yd, rx, ry);
            const int64_t t = int64_t(i) * 2'000'000 + 300'000'000; // after the settle time
            if (!as_gaze) {
                s.push(t, rx, ry);
            } else {
                double px, py;
                ASSERT_TRUE_OR(map->map(rx, ry, px, py));
                s.push(t, px, py);
            }
        }
        return s;
    }
    static void ASSERT_TRUE_OR(bool b) { EXPECT_TRUE(b); }
};

std::vector<fovea::CalTarget> nine_points(Emu& emu, int eye) {
    std::vector<fovea::CalTarget> t;
    for (double fy : {0.15, 0.5, 0.85})
        for (double fx : {0.15, 0.5, 0.85})
            t.push_back(emu.fixate(eye, fx * kGeo.width_px, fy * kGeo.height_px, 250, false, nullptr).calibration_target());
    return t;
}

TEST(Calibration, RecoversEmulatorMappingPerEye) {
    Emu emu;
    fovea::CalibrationParams p;
    for (int eye = 0; eye < 2; ++eye) {
        const auto r = fovea::fit_calibration(nine_points(emu, eye), p);
        ASSERT_TRUE(r.ok) << r.error;
        EXPECT_TRUE(r.dropped.empty());
        EXPECT_LT(r.condition, 100);
        EXPECT_LE(r.residual_mean_deg, 0.1);
        // Validate on a denser 5x5 grid of other points inside the calibrated area.
        std::vector<fovea::ValidationTarget> v;
        for (double fy : {0.2, 0.35, 0.5, 0.65, 0.8})
            for (double fx : {0.2, 0.35, 0.5, 0.65, 0.8})
                v.push_back(emu.fixate(eye, fx * kGeo.width_px, fy * kGeo.height_px, 250, true, &r.map).validation_target());
        const auto rep = fovea::validate(v, kGeo);
        ASSERT_TRUE(rep.ok) << rep.error;
        // Recovery between the targets too: the fit in visual angle leaves the
        // polynomial only the mild asin nonlinearity of the sin-law raw measure
        // (fitting px directly: 0.18 deg mean, see PixelSpaceFitInterpolatesWorse).
        EXPECT_LE(rep.accuracy_mean_deg, 0.1) << "eye " << eye;
        EXPECT_LE(rep.accuracy_max_deg, 0.25) << "eye " << eye;
        EXPECT_STREQ(rep.grade, "GOOD");
        RecordProperty("eye" + std::to_string(eye) + "_residual_mean_deg", std::to_string(r.residual_mean_deg));
        RecordProperty("eye" + std::to_string(eye) + "_validation_mean_deg", std::to_string(rep.accuracy_mean_deg));
        RecordProperty("eye" + std::to_string(eye) + "_validation_max_deg", std::to_string(rep.accuracy_max_deg));
        // White noise of 0.2 deg per axis: SD = 0.2*sqrt(2), RMS-S2S = sqrt(2) * SD.
        EXPECT_NEAR(rep.sd_mean_deg, 0.2 * std::sqrt(2.0), 0.03);
        EXPECT_NEAR(rep.rms_s2s_mean_deg / rep.sd_mean_deg, std::sqrt(2.0), 0.1);
    }
}

TEST(Calibration, PixelSpaceFitInterpolatesWorse) {
    // The same data fitted to pixels: a quadratic cannot follow tan(asin(raw))
    // between the targets, which is why degrees are the default.
    Emu emu;
    fovea::CalibrationParams px;
    px.fit_in_degrees = false;
    const auto r = fovea::fit_calibration(nine_points(emu, 0), px);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LE(r.residual_mean_deg, 0.1);
    std::vector<fovea::ValidationTarget> v;
    for (double fy : {0.2, 0.35, 0.5, 0.65, 0.8})
        for (double fx : {0.2, 0.35, 0.5, 0.65, 0.8})
            v.push_back(emu.fixate(0, fx * kGeo.width_px, fy * kGeo.height_px, 250, true, &r.map).validation_target());
    const auto rep = fovea::validate(v, kGeo);
    ASSERT_TRUE(rep.ok);
    EXPECT_GT(rep.accuracy_mean_deg, 0.12);
    EXPECT_LT(rep.accuracy_mean_deg, 0.3);
    RecordProperty("px_validation_mean_deg", std::to_string(rep.accuracy_mean_deg));
    RecordProperty("px_validation_max_deg", std::to_string(rep.accuracy_max_deg));
}

TEST(Calibration, ExactForAMappingInsideThePolynomialClass) {
    // Raw = a quadratic of the screen position (no noise): the fit must be exact.
    std::vector<fovea::CalTarget> t;
    std::vector<fovea::ValidationTarget> v;
    for (double fy : {0.1, 0.5, 0.9})
        for (double fx : {0.1, 0.5, 0.9}) {
            fovea::CalTarget c;
            c.target_x_px = fx * 1920;
            c.target_y_px = fy * 1080;
            // Invert the mapping numerically is not needed: choose raw, define screen.
            c.raw_x = 40 * (fx - 0.5) + 3;
            c.raw_y = 30 * (fy - 0.5) - 1;
            const double u = (c.raw_x - 3) / 20, w = (c.raw_y + 1) / 15;
            c.target_x_px = 960 + 800 * u + 30 * u * w + 20 * w * w;
            c.target_y_px = 540 + 450 * w + 25 * u * u;
            t.push_back(c);
        }
    fovea::CalibrationParams px;
    px.fit_in_degrees = false; // the mapping above is a polynomial in pixels
    const auto r = fovea::fit_calibration(t, px);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(r.residual_max_deg, 1e-9);
    double x, y;
    ASSERT_TRUE(r.map.map(3 + 20 * 0.3, -1 + 15 * -0.7, x, y));
    EXPECT_NEAR(x, 960 + 800 * 0.3 + 30 * 0.3 * -0.7 + 20 * 0.49, 1e-7);
    EXPECT_NEAR(y, 540 + 450 * -0.7 + 25 * 0.09, 1e-7);
}

TEST(Calibration, DropsAndReportsOutlierTarget) {
    Emu emu;
    auto t = nine_points(emu, 0);
    t.push_back(t[4]); // a 10th point whose raw data come from looking 3 deg away
    t.back().target_x_px = kGeo.x_px(kGeo.x_deg(t.back().target_x_px) + 3.0);
    t.back().target_y_px += 1; // distinct from target 4
    const auto r = fovea::fit_calibration(t, {});
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_EQ(r.dropped.size(), 1u);
    EXPECT_EQ(r.dropped[0], 9u);
    EXPECT_GT(r.residual_deg[9], 1.0);
    EXPECT_LE(r.residual_mean_deg, 0.1);
}

TEST(Calibration, RefusesDegenerateInput) {
    Emu emu;
    std::vector<fovea::CalTarget> line;
    for (double fx : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}) // all on one row: v constant
        line.push_back(emu.fixate(0, fx * kGeo.width_px, 540, 50, false, nullptr).calibration_target());
    const auto r = fovea::fit_calibration(line, {});
    EXPECT_FALSE(r.ok);
    EXPECT_FALSE(r.error.empty());
    auto few = nine_points(emu, 0);
    few.resize(5);
    EXPECT_FALSE(fovea::fit_calibration(few, {}).ok);
    auto bad = nine_points(emu, 0);
    bad[2].raw_x = NAN; // a target without data: dropped, 8 remain, still fits
    const auto r2 = fovea::fit_calibration(bad, {});
    EXPECT_TRUE(r2.ok) << r2.error;
    ASSERT_EQ(r2.dropped.size(), 1u);
    double x, y;
    EXPECT_FALSE(r2.map.map(NAN, 0, x, y));
}

TEST(Validation, ReportsAccuracyOfAKnownOffset) {
    std::vector<fovea::ValidationTarget> v(1);
    v[0].target_x_px = 960;
    v[0].target_y_px = 540;
    const double off_px = kGeo.x_px(1.0) - 960; // 1 deg right of centre
    for (int i = 0; i < 100; ++i) v[0].samples_px.push_back({960 + off_px, 540});
    const auto rep = fovea::validate(v, kGeo);
    ASSERT_TRUE(rep.ok);
    EXPECT_NEAR(rep.accuracy_mean_deg, 1.0, 1e-9);
    EXPECT_NEAR(rep.rms_s2s_mean_deg, 0.0, 1e-9);
    EXPECT_STREQ(rep.grade, "FAIR");
}

} // namespace

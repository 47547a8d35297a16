// Binocular 3D gaze: exact recovery of known targets, the guards for
// parallel/diverging rays and zero IPD, the world transform by head pose,
// and float/double agreement.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vergence.h"

namespace {

using fovea::V3;

const fovea::DepthLimits kLim{};

V3<double> eye(int e) { return {(e == 0 ? -0.0315 : 0.0315), 0, 0}; }

TEST(RayMidpoint, RecoversIntersectingTarget) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 1000; ++i) {
        const V3<double> t{0.5 * u(rng), 0.3 * u(rng), -(1.75 + 1.45 * u(rng))}; // 0.3..3.2 m
        const auto h = fovea::ray_midpoint(eye(0), t - eye(0), eye(1), t - eye(1), kLim);
        ASSERT_FALSE(h.flagged);
        EXPECT_NEAR(h.point.x, t.x, 1e-9);
        EXPECT_NEAR(h.point.y, t.y, 1e-9);
        EXPECT_NEAR(h.point.z, t.z, 1e-9);
        EXPECT_NEAR(h.miss, 0, 1e-9);
    }
}

TEST(RayMidpoint, ParallelDivergingAndZeroIpdAreFlaggedAndBounded) {
    const V3<double> fwd{0, 0, -1};
    auto check = [](const fovea::RayHit<double>& h) {
        EXPECT_TRUE(h.flagged);
        EXPECT_TRUE(fovea::all_finite(h.point));
        EXPECT_LE(h.depth, kLim.max_depth_m + 1e-12);
        EXPECT_TRUE(std::isfinite(h.miss));
    };
    check(fovea::ray_midpoint(eye(0), fwd, eye(1), fwd, kLim));                       // parallel
    check(fovea::ray_midpoint(eye(0), V3<double>{-0.1, 0, -1}, eye(1), V3<double>{0.1, 0, -1}, kLim)); // diverging
    check(fovea::ray_midpoint(V3<double>{}, V3<double>{0.01, 0, -1}, V3<double>{}, V3<double>{-0.01, 0, -1}, kLim)); // zero IPD
    check(fovea::ray_midpoint(eye(0), V3<double>{}, eye(1), fwd, kLim));             // zero direction
    check(fovea::ray_midpoint(eye(0), V3<double>{NAN, 0, -1}, eye(1), fwd, kLim));   // NaN
    check(fovea::ray_midpoint(eye(0), V3<double>{INFINITY, 0, -1}, eye(1), fwd, kLim));
    // Nearly parallel: huge but finite intersection is clamped, not published.
    check(fovea::ray_midpoint(eye(0), V3<double>{1e-6, 0, -1}, eye(1), V3<double>{-1e-6, 0, -1}, kLim));
}

TEST(ScreenDisparity, SeedEquationOneIsExactForEyesOnTheBaseline) {
    const double b = 0.063, f = 0.65;
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 1000; ++i) {
        const V3<double> t{0.4 * u(rng), 0.3 * u(rng), -(1.6 + 1.3 * u(rng))};
        double x[2], y[2];
        for (int e = 0; e < 2; ++e) { // where each eye's line of sight crosses the screen
            const V3<double> d = t - eye(e);
            const double s = -f / d.z;
            x[e] = eye(e).x + d.x * s;
            y[e] = d.y * s;
        }
        const auto h = fovea::screen_disparity(x[0], y[0], x[1], y[1], b, f, kLim);
        ASSERT_FALSE(h.flagged);
        EXPECT_NEAR(h.point.x, t.x, 1e-9);
        EXPECT_NEAR(h.point.y, t.y, 1e-9);
        EXPECT_NEAR(h.point.z, t.z, 1e-9);
    }
    // x_l - x_r + b <= 0: parallel or diverging; zero IPD; all flagged and bounded.
    for (auto h : {fovea::screen_disparity(0.0, 0.0, 0.063, 0.0, b, f, kLim),
                   fovea::screen_disparity(0.0, 0.0, 0.1, 0.0, b, f, kLim),
                   fovea::screen_disparity(0.0, 0.0, 0.0, 0.0, 0.0, f, kLim),
                   fovea::screen_disparity(double(NAN), 0.0, 0.0, 0.0, b, f, kLim)}) {
        EXPECT_TRUE(h.flagged);
        EXPECT_TRUE(fovea::all_finite(h.point));
        EXPECT_LE(h.depth, kLim.max_depth_m + 1e-12);
    }
}

TEST(RayMidpoint, FloatAgreesWithDouble) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
        const V3<double> t{0.3 * u(rng), 0.2 * u(rng), -(0.3 + 1.35 * (u(rng) + 1))};
        const V3<double> d1 = t - eye(0) + V3<double>{0.002 * u(rng), 0.002 * u(rng), 0};
        const V3<double> d2 = t - eye(1);
        const auto hd = fovea::ray_midpoint(eye(0), d1, eye(1), d2, kLim);
        auto f = [](const V3<double>& v) { return V3<float>{float(v.x), float(v.y), float(v.z)}; };
        const auto hf = fovea::ray_midpoint(f(eye(0)), f(d1), f(eye(1)), f(d2), kLim);
        if (hd.flagged != hf.flagged) continue; // only at the clamp boundary
        worst = std::max(worst, std::fabs(double(hf.depth) - hd.depth) / hd.depth);
    }
    // Stated tolerance (docs/accuracy.md): float depth within 1e-3 relative up to 3 m.
    EXPECT_LT(worst, 1e-3);
}

fovea_gaze_sample gaze_at(const V3<double>& target, const fovea::ViewGeometry& g) {
    fovea_gaze_sample s{};
    s.h.t_host_ns = 1'000'000;
    s.h.t_device_ns = FOVEA_TIME_NONE;
    for (int e = 0; e < 2; ++e) {
        const V3<double> d = target - eye(e);
        const double k = -g.distance_m / d.z;
        const V3<double> p = eye(e) + d * k;
        s.eye[e].x_px = float(g.width_px / 2 + p.x * g.width_px / g.width_m);
        s.eye[e].y_px = float(g.height_px / 2 - p.y * g.height_px / g.height_m);
        s.eye[e].valid = FOVEA_EYE_GAZE;
    }
    return s;
}

TEST(Vergence3D, WorldPointFollowsHeadPoseAndSensorOffset) {
    fovea::VergenceParams p;
    p.method = fovea::VergenceMethod::RayMidpoint;
    p.eyes_in_sensor_m[1] = -0.10; // eyes 10 cm below the receiver on the HMD
    fovea::Vergence3D v(p);
    const V3<double> target{0.05, 0.02, -0.8};
    fovea_head_pose pose{};
    pose.h.flags = FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION;
    pose.position_m[0] = 1.0f;
    pose.position_m[1] = 1.5f;
    pose.position_m[2] = 2.0f;
    const auto q = fovea::axis_angle(V3<double>{0, 1, 0}, fovea::kPi / 2); // 90 deg yaw left
    pose.orientation[0] = float(q.w);
    pose.orientation[1] = float(q.x);
    pose.orientation[2] = float(q.y);
    pose.orientation[3] = float(q.z);
    fovea_gaze3d out;
    ASSERT_TRUE(v.push(gaze_at(target, p.geometry), &pose, out));
    ASSERT_TRUE(out.h.flags & FOVEA_G3D_WORLD);
    EXPECT_NEAR(out.point[2], -0.8, 2e-4); // float px quantisation
    const V3<double> in_sensor{target.x, target.y - 0.10, target.z};
    const V3<double> w = fovea::rotate(q, in_sensor) + V3<double>{1.0, 1.5, 2.0};
    EXPECT_NEAR(out.point_world[0], w.x, 1e-3);
    EXPECT_NEAR(out.point_world[1], w.y, 1e-3);
    EXPECT_NEAR(out.point_world[2], w.z, 1e-3);
    // A broken pose record: no world point, nothing non-finite.
    pose.orientation[0] = pose.orientation[1] = pose.orientation[2] = pose.orientation[3] = 0;
    ASSERT_TRUE(v.push(gaze_at(target, p.geometry), &pose, out));
    EXPECT_FALSE(out.h.flags & FOVEA_G3D_WORLD);
}

TEST(Vergence3D, MonocularAndInvalidInput) {
    fovea::Vergence3D v;
    const fovea::ViewGeometry g;
    fovea_gaze_sample s = gaze_at({0, 0, -1}, g);
    s.eye[1].valid = 0;
    fovea_gaze3d out;
    ASSERT_TRUE(v.push(s, nullptr, out));
    EXPECT_TRUE(out.h.flags & FOVEA_G3D_MONOCULAR);
    EXPECT_TRUE(out.h.flags & FOVEA_G3D_DEPTH_FLAGGED);
    EXPECT_TRUE(std::isfinite(out.depth_m));
    s.eye[0].valid = 0;
    EXPECT_FALSE(v.push(s, nullptr, out));
    s = gaze_at({0, 0, -1}, g);
    s.eye[0].x_px = NAN;
    s.eye[1].x_px = INFINITY;
    EXPECT_FALSE(v.push(s, nullptr, out));
}

TEST(Vergence3D, FilteredBeatsRawOnNoisyFixation) {
    std::mt19937 rng(4);
    std::normal_distribution<double> n(0, 0.5 * fovea::kDeg);
    fovea::VergenceParams pf, pr;
    pr.method = fovea::VergenceMethod::RayMidpoint;
    fovea::Vergence3D vf(pf), vr(pr);
    const fovea::ViewGeometry g;
    double ef = 0, er = 0;
    for (int i = 0; i < 1500; ++i) {
        fovea_gaze_sample s = gaze_at({0, 0, -1}, g);
        s.h.t_host_ns = int64_t(i) * 2'000'000;
        for (auto& e : s.eye) { // ~0.5 deg per eye, in pixels at the screen
            e.x_px += float(std::tan(n(rng)) * g.distance_m * g.width_px / g.width_m);
            e.y_px += float(std::tan(n(rng)) * g.distance_m * g.height_px / g.height_m);
        }
        fovea_gaze3d a, b;
        ASSERT_TRUE(vf.push(s, nullptr, a));
        ASSERT_TRUE(vr.push(s, nullptr, b));
        if (i > 500) {
            ef += std::fabs(a.depth_m - 1.0);
            er += std::fabs(b.depth_m - 1.0);
        }
    }
    EXPECT_LT(ef, 0.3 * er);
}

} // namespace

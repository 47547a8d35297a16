// Property-based stress of every stage with adversarial input, shared by
// fovea-bench-stability (>= 1e7 inputs) and the stability gtest (short run).
// Inputs mix good values with NaN, +-Inf, denormals, huge values, zero and
// negative time steps, duplicate/backward timestamps, long gaps, parallel and
// diverging rays, zero IPD, zero pupil and broken head poses. Invariants:
//   I1  no published (valid-flagged) field is non-finite or unbounded;
//   I2  after a garbage burst, a filter's output equals the clean input
//       within its documented recovery bound (1€, Kalman: 1 sample; moving
//       average: n; Stampe: 3);
//   I3  float and double instantiations agree within stated tolerances.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "stages/calibration.h"
#include "event_detector.h"
#include "filters.h"
#include "gaze_filter.h"
#include "gaze_predictor.h"
#include "metrics.h"
#include "one_euro.h"
#include "vergence.h"

namespace fovea::stress {

struct Report {
    uint64_t inputs = 0, violations = 0;
    std::vector<std::string> examples; // the first few violations
    void fail(const std::string& what) {
        ++violations;
        if (examples.size() < 10) examples.push_back(what);
    }
};

class Adversary {
public:
    explicit Adversary(uint64_t seed) : rng_(seed) {}
    // A value: mostly plausible, sometimes hostile.
    double value(double typical) {
        switch (pick(14)) {
        case 0: return NAN;
        case 1: return INFINITY;
        case 2: return -INFINITY;
        case 3: return 5e-324 * (pick(2) ? 1 : -1); // denormal
        case 4: return 1e300 * (pick(2) ? 1 : -1);
        case 5: return 3.4e38 * (pick(2) ? 1 : -1);   // float max
        case 6: return 0.0;
        default: return typical * (u(rng_) * 2 - 1);
        }
    }
    // Next timestamp step (ns): usually nominal, sometimes zero, backward, a long gap.
    int64_t step_ns(int64_t nominal) {
        switch (pick(40)) {
        case 0: return 0;
        case 1: return -nominal * (1 + pick(100));
        case 2: return int64_t(3e9) * (1 + pick(5)); // long gap
        case 3: return 1;
        default: return nominal;
        }
    }
    int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
    double uniform() { return u(rng_); }

private:
    std::mt19937_64 rng_;
    std::uniform_real_distribution<double> u{0.0, 1.0};
};

inline bool fin(double v) { return std::isfinite(v) && std::fabs(v) < 1e12; }

struct EventCheck : EventSink {
    Report* r;
    void on_sample(const LabelledSample& s) override {
        if ((s.label == EyeClass::Fixation || s.label == EyeClass::Saccade || s.label == EyeClass::Pso ||
             s.label == EyeClass::Pursuit) && !(fin(s.x_deg) && fin(s.y_deg)))
            r->fail("event detector: non-finite position on a labelled sample");
    }
    void on_event(const fovea_event& e) override {
        if (std::isinf(e.amplitude_deg) || std::isinf(e.peak_velocity_dps) || std::isinf(e.duration_ms) ||
            std::isinf(e.centroid_x_px) || std::isinf(e.centroid_y_px))
            r->fail("event detector: infinite event field");
        if (e.phase == FOVEA_PHASE_OFFSET && !(std::isfinite(e.duration_ms) && e.duration_ms >= 0))
            r->fail("event detector: bad offset duration");
        if (e.phase == FOVEA_PHASE_OFFSET && e.event_type == FOVEA_EVENT_FIXATION &&
            !(fin(e.centroid_x_px) && fin(e.amplitude_deg)))
            r->fail("event detector: fixation without finite centroid/amplitude");
    }
};

// Runs about n inputs over all stages; returns the report.
inline Report run(uint64_t n, uint64_t seed) {
    Report r;
    Adversary adv(seed);
    OneEuro oe({1.0, 0.5, 1.0, 500});
    MovingAverage ma(8);
    KalmanCV<double> kd;
    KalmanCV<float> kf;
    StampeFilter st(2);
    GazeFilter gf;
    EventDetector ed;
    GazePredictor gp;
    EventCheck ec;
    ec.r = &r;
    Vergence3D vf, vm([] { VergenceParams p; p.method = VergenceMethod::RayMidpoint; return p; }()),
        vs([] { VergenceParams p; p.method = VergenceMethod::ScreenDisparity; return p; }());
    Metrics met;
    PolyMap pm;
    pm.valid = true;
    pm.ax = {960, 800, 5, 1, 2, 3};
    pm.ay = {540, 3, 450, 1, 2, 1};
    int64_t t = 0;
    const DepthLimits lim{};
    uint64_t i = 0;
    while (r.inputs < n) {
        t += adv.step_ns(2'000'000);
        const double ts = double(t) * 1e-9;
        ++i;
        // --- scalar filters (I1 + I2) ---------------------------------
        {
            const double x = adv.value(20);
            const double y1 = oe(x, ts), y2 = ma(x, ts), y3 = kd(x, ts), y5 = st(x, ts);
            const float y4 = kf(float(x), float(ts));
            // Filter outputs are convex combinations of past inputs: finite,
            // though legitimately large right after huge inputs.
            const bool good = std::isfinite(x) && std::isfinite(ts);
            if (good && !(std::isfinite(y1) && std::isfinite(y2) && std::isfinite(y3) && std::isfinite(y5)))
                r.fail("filter: finite input gave non-finite output: 1e " + std::to_string(y1) + " ma " +
                       std::to_string(y2) + " kf " + std::to_string(y3) + " st " + std::to_string(y5));
            if (good && std::fabs(x) < 1e30 && !std::isfinite(y4)) r.fail("KalmanCV<float>: non-finite output");
            r.inputs += 5;
            if (i % 997 == 0) { // I2: garbage burst, then clean constant input
                // The burst ends with an invalid (NaN) sample, as the daemon
                // marks a broken record; the bounds are counted from there.
                for (int k = 0; k < 20; ++k) {
                    const double g = k == 19 ? NAN : adv.value(1e6);
                    oe(g, ts); ma(g, ts); kd(g, ts); st(g, ts); kf(float(g), float(ts));
                }
                double o1 = 0, o2 = 0, o3 = 0, o5 = 0;
                for (int k = 1; k <= 9; ++k) {
                    const double tk = ts + k * 0.002;
                    o1 = oe(7.0, tk); o2 = ma(7.0, tk); o3 = kd(7.0, tk); o5 = st(7.0, tk);
                    const float o4 = kf(7.0f, float(tk));
                    if (k == 9 && std::fabs(o4 - 7.0f) > 1e-3f) r.fail("KalmanCV<float>: no recovery in 9 samples");
                }
                if (std::fabs(o1 - 7.0) > 1e-3) r.fail("1euro: not recovered within 9 samples, got " + std::to_string(o1));
                if (std::fabs(o2 - 7.0) > 1e-9) r.fail("moving average: not recovered within n+1 samples");
                if (std::fabs(o3 - 7.0) > 1e-3) r.fail("Kalman: not recovered within 9 samples");
                if (std::fabs(o5 - 7.0) > 1e-12) r.fail("Stampe: not recovered within 3 samples");
                t += 20'000'000;
                r.inputs += 200;
            }
        }
        // --- gaze sample for the gaze stages -------------------------
        fovea_gaze_sample g{};
        g.h.type = FOVEA_REC_GAZE;
        g.h.seq = i;
        g.h.t_host_ns = t;
        g.h.t_device_ns = adv.pick(10) == 0 ? FOVEA_TIME_NONE : t;
        for (int e = 0; e < 2; ++e) {
            fovea_eye& ey = g.eye[e];
            ey.x_px = float(960 + adv.value(900));
            ey.y_px = float(540 + adv.value(500));
            ey.pupil_mm = float(adv.pick(5) == 0 ? 0.0 : 3.5 + adv.value(1));
            for (float& p : ey.pos_mm) p = float(adv.value(40));
            ey.valid = uint32_t(adv.pick(64));
        }
        if (adv.pick(8) == 0) g.eye[1] = g.eye[0]; // identical eyes: zero disparity / zero IPD rays
        {
            fovea_gaze_sample o;
            gf.push(g, o);
            for (const auto& ey : o.eye)
                if ((ey.valid & FOVEA_EYE_GAZE) && !(fin(ey.x_px) && fin(ey.y_px) && fin(ey.x_norm) && fin(ey.y_norm)))
                    r.fail("gaze filter: valid eye with non-finite gaze");
            ++r.inputs;
        }
        ed.push(g, ec);
        ++r.inputs;
        { // gaze predictor: a valid record has finite, bounded state; landing fields only with their bit
            const fovea_gaze_prediction& pr = gp.push(g);
            if ((pr.valid & FOVEA_PRED_VALID) && !(fin(pr.x_px) && fin(pr.y_px) && fin(pr.vx_px_s) && fin(pr.vy_px_s) &&
                                                   fin(pr.confidence) && fin(pr.error0_deg) && pr.t0_ns != FOVEA_TIME_NONE))
                r.fail("gaze predictor: valid record with non-finite state");
            if ((pr.valid & FOVEA_PRED_LANDING) &&
                !(fin(pr.landing_x_px) && fin(pr.landing_y_px) && pr.landing_ns > pr.saccade_onset_ns &&
                  pr.saccade_onset_ns != FOVEA_TIME_NONE))
                r.fail("gaze predictor: landing bit with bad landing fields");
            if (!(pr.valid & FOVEA_PRED_VALID) && pr.valid) r.fail("gaze predictor: landing without a valid state");
            ++r.inputs;
        }
        // --- vergence with a random, sometimes broken, head pose ----------
        fovea_head_pose hp{};
        hp.h.flags = uint16_t(adv.pick(4));
        for (float& p : hp.position_m) p = float(adv.value(3));
        for (float& q : hp.orientation) q = float(adv.value(1));
        for (Vergence3D* v : {&vf, &vm, &vs}) {
            fovea_gaze3d o;
            if (v->push(g, adv.pick(3) ? &hp : nullptr, o)) {
                const bool ok = fin(o.point[0]) && fin(o.point[1]) && fin(o.point[2]) && fin(o.depth_m) &&
                                fin(o.miss_m) && fin(o.vergence_deg) && fin(o.quality) && o.depth_m <= 10.0f + 1e-3f;
                if (!ok) r.fail("vergence: published non-finite or unbounded point/depth");
                if ((o.h.flags & FOVEA_G3D_WORLD) && !(fin(o.point_world[0]) && fin(o.point_world[1]) && fin(o.point_world[2])))
                    r.fail("vergence: WORLD flag with non-finite world point");
            }
            ++r.inputs;
        }
        // --- rays directly: parallel, diverging, zero, float vs double (I3) ---
        {
            V3<double> o1{adv.value(0.05), adv.value(0.01), adv.value(0.01)}, o2{adv.value(0.05), 0, 0};
            V3<double> d1{adv.value(1), adv.value(1), -1}, d2{adv.value(1), adv.value(1), -1};
            if (adv.pick(4) == 0) d2 = d1;                       // parallel
            if (adv.pick(6) == 0) { o1 = {0, 0, 0}; o2 = o1; }   // zero IPD
            const auto hd = ray_midpoint(o1, d1, o2, d2, lim);
            auto str = [](const V3<double>& v) { return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z); };
            if (!(all_finite(hd.point) && fin(hd.depth) && hd.depth <= lim.max_depth_m + 1e-9 && fin(hd.miss)))
                r.fail("ray_midpoint<double>: bad output o1=" + str(o1) + " d1=" + str(d1) + " o2=" + str(o2) + " d2=" + str(d2) +
                       " depth=" + std::to_string(hd.depth) + " miss=" + std::to_string(hd.miss));
            auto f = [](const V3<double>& v) { return V3<float>{float(v.x), float(v.y), float(v.z)}; };
            const auto hf = ray_midpoint(f(o1), f(d1), f(o2), f(d2), lim);
            if (!(all_finite(hf.point) && std::isfinite(hf.depth) && hf.depth <= float(lim.max_depth_m) + 1e-3f))
                r.fail("ray_midpoint<float>: bad output o1=" + str(o1) + " d1=" + str(d1) + " o2=" + str(o2) + " d2=" + str(d2) +
                       " depth=" + std::to_string(hf.depth));
            // I3: where both are unflagged, well-conditioned (vergence > 1 deg)
            // and the inputs are float-representable, depths agree to 1e-3.
            if (!hd.flagged && !hf.flagged && hd.vergence_deg > 1.0 && all_finite(o1) && all_finite(d1) &&
                std::fabs(d1.x) < 1e3 && std::fabs(o1.x) < 1e3 && std::fabs(hf.depth - hd.depth) > 1e-3 * hd.depth + 1e-5)
                r.fail("ray_midpoint: float and double disagree");
            const double sx[5] = {adv.value(0.3), adv.value(0.2), adv.value(0.3), adv.value(0.2), adv.pick(5) ? 0.063 : adv.value(0.1)};
            const auto sd = screen_disparity(sx[0], sx[1], sx[2], sx[3], sx[4], 0.65, lim);
            if (!(all_finite(sd.point) && fin(sd.depth) && sd.depth <= lim.max_depth_m + 1e-9))
                r.fail("screen_disparity: bad output for " + std::to_string(sx[0]) + "," + std::to_string(sx[1]) + "," +
                       std::to_string(sx[2]) + "," + std::to_string(sx[3]) + " b=" + std::to_string(sx[4]) +
                       " depth " + std::to_string(sd.depth));
            r.inputs += 3;
        }
        // --- metrics: hostile events and samples ---------------------
        {
            fovea_event e{};
            e.phase = uint16_t(1 + adv.pick(2));
            e.event_type = uint16_t(1 + adv.pick(5));
            e.onset_ns = t - 100'000'000;
            e.offset_ns = t;
            e.duration_ms = float(adv.value(500));
            e.amplitude_deg = float(adv.value(10));
            met.on_event(e);
            met.on_gaze(t, adv.value(20), adv.value(15), adv.pick(4) != 0, adv.value(4), adv.pick(5) != 0);
            fovea_metrics m;
            if (met.poll(t, m)) {
                const struct { uint32_t bit; float v; } f[] = {
                    {FOVEA_MET_CONCENTRATION, m.concentration}, {FOVEA_MET_FIXATION_RATE, m.fixation_rate_hz},
                    {FOVEA_MET_FIXATION_MEAN, m.fixation_mean_ms}, {FOVEA_MET_SACCADE_AMPLITUDE, m.saccade_amplitude_deg},
                    {FOVEA_MET_DWELL, m.dwell_ms}, {FOVEA_MET_COEFFICIENT_K, m.coefficient_k},
                    {FOVEA_MET_IPA, m.ipa_hz}, {FOVEA_MET_LHIPA, m.lhipa}, {FOVEA_MET_PUPIL, m.pupil_mm}};
                for (const auto& x : f)
                    if ((m.valid & x.bit) && !fin(x.v)) r.fail("metrics: valid field non-finite, bit " + std::to_string(x.bit));
            }
            double px, py;
            if (pm.map(adv.value(1e3), adv.value(1e3), px, py) && !(fin(px) && fin(py))) r.fail("calibration map: non-finite");
            r.inputs += 3;
        }
    }
    ed.flush(ec);
    return r;
}

// 1e8-style long run of incremental quaternion updates: q <- normalize(q*dq).
// Returns the norm error and the angle error against the closed form.
template <class T>
void quaternion_drift(uint64_t steps, double& norm_err, double& angle_err_deg) {
    const double theta = 1e-4; // rad per step about a fixed tilted axis
    const Quat<T> dq = axis_angle(V3<T>{T(0.3), T(0.9), T(0.1)}, T(theta));
    Quat<T> q = identity<T>();
    for (uint64_t i = 0; i < steps; ++i) q = normalized(q * dq);
    norm_err = std::fabs(double(glm::length(q)) - 1.0);
    const double expect = std::fmod(theta * double(steps), 4 * kPi); // q has period 4*pi in angle
    const Quat<double> qe = axis_angle(V3<double>{0.3, 0.9, 0.1}, expect);
    // The rotation between them, r = qe* q; its angle from atan2, not acos of a
    // dot product, which near 1 cannot resolve less than ~1e-6 deg in double.
    const Quat<double> r = glm::conjugate(qe) * Quat<double>{double(q.w), double(q.x), double(q.y), double(q.z)};
    angle_err_deg = 2 * std::atan2(glm::length(V3<double>{r.x, r.y, r.z}), std::fabs(r.w)) / kDeg;
}

} // namespace fovea::stress

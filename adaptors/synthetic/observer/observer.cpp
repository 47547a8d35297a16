#include "observer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fovea::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMs = 1e6; // ns per ms

// Minimum-jerk position profile, 0..1 over u in 0..1 (smooth saccade shape).
double min_jerk(double u) {
    u = std::clamp(u, 0.0, 1.0);
    return u * u * u * (10 - 15 * u + 6 * u * u);
}

} // namespace

ObserverParams::Mode parse_mode(const char* s, bool* ok) {
    *ok = true;
    if (!std::strcmp(s, "constant")) return ObserverParams::Mode::Constant;
    if (!std::strcmp(s, "random")) return ObserverParams::Mode::Random;
    if (!std::strcmp(s, "scripted")) return ObserverParams::Mode::Scripted;
    *ok = false;
    return ObserverParams::Mode::Random;
}

Observer::Observer(const ObserverParams& p) : p_(p), rng_(p.seed), pupil_rng_(p.seed ^ 0x9e3779b97f4a7c15ull) {
    const Screen& s = p_.screen;
    auto to_deg = [&](const Target& t, double& x, double& y) {
        x = s.x_deg(t.x_norm * s.width_px);
        y = s.y_deg(t.y_norm * s.height_px);
    };
    depth_ = p_.vergence_depth_m > 0 ? p_.vergence_depth_m : s.distance_m;
    if (p_.mode == ObserverParams::Mode::Constant) {
        to_deg(p_.constant, fx_, fy_);
        if (p_.constant.depth_m > 0) depth_ = p_.constant.depth_m;
    } else if (p_.mode == ObserverParams::Mode::Scripted && !p_.script.empty()) {
        to_deg(p_.script[0], fx_, fy_);
        if (p_.script[0].depth_m > 0) depth_ = p_.script[0].depth_m;
    }
    begin_fixation(0);
    if (p_.mode == ObserverParams::Mode::Scripted && !p_.script.empty())
        seg_end_ = static_cast<int64_t>(p_.script[0].dwell_ms * kMs);
    next_blink_ = p_.blink_rate_hz > 0 && p_.mode == ObserverParams::Mode::Random
                      ? static_cast<int64_t>(-std::log(1 - uniform()) / p_.blink_rate_hz * 1e9)
                      : INT64_MAX;
    at(0);
}

void Observer::begin_fixation(int64_t t) {
    phase_ = Phase::Fixation;
    seg_start_ = t;
    drift_x_ = drift_y_ = 0;
    if (p_.mode == ObserverParams::Mode::Random) {
        // Exponential tail above a minimum: roughly the shape of free-viewing
        // fixations (reading: shorter, 225 ms mean, Rayner 1998).
        const double mean = p_.scene == ObserverParams::Scene::Reading ? 225.0 : p_.fixation_mean_ms;
        const double mn = std::min(p_.fixation_min_ms, mean * 0.9);
        double d = mn - std::log(1 - uniform()) * (mean - mn);
        seg_end_ = t + static_cast<int64_t>(d * kMs);
    } else {
        seg_end_ = INT64_MAX;
    }
}

void Observer::begin_saccade(int64_t t, double to_x, double to_y, double depth) {
    phase_ = Phase::Saccade;
    from_x_ = fx_ + drift_x_;
    from_y_ = fy_ + drift_y_;
    to_x_ = to_x;
    to_y_ = to_y;
    from_depth_ = depth_;
    to_depth_ = depth;
    amp_ = std::hypot(to_x_ - from_x_, to_y_ - from_y_);
    seg_start_ = t;
    seg_end_ = t + static_cast<int64_t>(saccade_duration_ms(amp_) * kMs);
    if (amp_ > 0) {
        pso_dir_x_ = (to_x_ - from_x_) / amp_;
        pso_dir_y_ = (to_y_ - from_y_) / amp_;
    }
}

void Observer::next_target(int64_t t) {
    const Screen& s = p_.screen;
    if (p_.mode == ObserverParams::Mode::Scripted && !p_.script.empty()) {
        if (script_i_ + 1 >= p_.script.size() && !p_.loop) {
            seg_end_ = INT64_MAX; // hold the last target
            return;
        }
        script_i_ = (script_i_ + 1) % p_.script.size();
        target_onset_ = t;
        const Target& g = p_.script[script_i_];
        double d = g.depth_m > 0 ? g.depth_m : (p_.vergence_depth_m > 0 ? p_.vergence_depth_m : s.distance_m);
        begin_saccade(t, s.x_deg(g.x_norm * s.width_px), s.y_deg(g.y_norm * s.height_px), d);
        return;
    }
    if (p_.scene == ObserverParams::Scene::Reading) {
        // Words ~2 deg apart along a line; a return sweep to the next line.
        double half_w = s.x_deg(s.width_px * 0.9), half_h = s.y_deg(s.height_px * 0.9);
        double nx = fx_ + 1.5 + uniform(), ny = fy_ + 0.1 * gauss();
        if (++reading_word_ >= 10 || nx > half_w) {
            reading_word_ = 0;
            nx = -half_w * 0.6 + 0.5 * gauss();
            ny = fy_ + 1.2;
            if (ny > half_h) ny = -half_h * 0.8;
        }
        begin_saccade(t, nx, ny, depth_);
        return;
    }
    // Random: amplitude uniform in [min,max], direction uniform, kept on screen.
    double half_w = s.x_deg(s.width_px * 0.95), half_h = s.y_deg(s.height_px * 0.95);
    for (int tries = 0; tries < 16; ++tries) {
        double a = p_.saccade_min_deg + uniform() * (p_.saccade_max_deg - p_.saccade_min_deg);
        double th = uniform() * 2 * kPi;
        double nx = fx_ + a * std::cos(th), ny = fy_ + a * std::sin(th);
        if (std::fabs(nx) < half_w && std::fabs(ny) < half_h) {
            begin_saccade(t, nx, ny, depth_);
            return;
        }
    }
    begin_saccade(t, 0, 0, depth_); // back to the centre
}

void Observer::fill_eyes(double cx, double cy, double depth) {
    const Screen& s = p_.screen;
    // Cyclopean point on a plane at `depth` (m) along the view axis; each eye
    // at x = -+ipd/2 looks at it; where its line of sight crosses the screen
    // plane is its gaze point (screen disparity).
    double px = std::tan(cx * kDeg) * depth, py = std::tan(cy * kDeg) * depth;
    double scale = s.distance_m / depth;
    for (int e = 0; e < 2; ++e) {
        double ex = (e == 0 ? -0.5 : 0.5) * p_.ipd_m;
        double sx = ex + (px - ex) * scale; // m on the screen, from the centre
        double sy = py * scale;
        EyeTruth& o = truth_.eye[e];
        o.x_px = s.width_px / 2 + sx * (s.width_px / s.width_m);
        o.y_px = s.height_px / 2 + sy * (s.height_px / s.height_m);
        o.x_deg = s.x_deg(o.x_px);
        o.y_deg = s.y_deg(o.y_px);
        p_.raw.raw(e, o.x_deg, o.y_deg, o.raw_x, o.raw_y);
    }
    truth_.depth_m = depth;
    truth_.target_x_norm = (s.width_px / 2 + px * scale * (s.width_px / s.width_m)) / s.width_px;
    truth_.target_y_norm = (s.height_px / 2 + py * scale * (s.height_px / s.height_m)) / s.height_px;
}

const Truth& Observer::at(int64_t t) {
    if (t < last_t_) t = last_t_; // the model never runs backwards
    double dt = (t - last_t_) * 1e-9;
    last_t_ = t;

    // Segment transitions (loop: a long gap may cross several segments).
    for (int guard = 0; guard < 64 && t >= seg_end_; ++guard) {
        int64_t end = seg_end_;
        if (phase_ == Phase::Fixation) {
            next_target(end);
            if (phase_ == Phase::Fixation) break; // held last target
        } else if (phase_ == Phase::Saccade) {
            fx_ = to_x_;
            fy_ = to_y_;
            depth_ = to_depth_;
            pso_end_ = p_.pso && amp_ > 2 ? end + static_cast<int64_t>(20 * kMs) : end;
            begin_fixation(end);
            pursuit_ = false;
            if (p_.pursuit_prob > 0 && p_.mode == ObserverParams::Mode::Random && uniform() < p_.pursuit_prob) {
                const double v = p_.pursuit_min_dps + uniform() * (p_.pursuit_max_dps - p_.pursuit_min_dps);
                const double th = uniform() * 2 * kPi;
                pursuit_ = true;
                pv_x_ = v * std::cos(th);
                pv_y_ = v * std::sin(th);
            }
            if (p_.mode == ObserverParams::Mode::Scripted && !p_.script.empty()) // shown on a schedule:
                seg_end_ = std::max(end + int64_t(kMs),          // the saccade is part of the dwell
                                    target_onset_ + static_cast<int64_t>(p_.script[script_i_].dwell_ms * kMs));
        } else { // blink over: resume fixating where the eye was
            begin_fixation(end);
        }
    }
    // Blinks interrupt fixations only (as they mostly do).
    if (phase_ == Phase::Fixation && t >= next_blink_ && t >= pso_end_) {
        phase_ = Phase::Blink;
        seg_start_ = t;
        seg_end_ = t + static_cast<int64_t>(p_.blink_ms * kMs);
        next_blink_ = seg_end_ + static_cast<int64_t>(-std::log(1 - uniform()) / p_.blink_rate_hz * 1e9);
    }

    double cx = fx_, cy = fy_, depth = depth_;
    truth_.label = Label::Fixation;
    if (phase_ == Phase::Saccade) {
        double u = double(t - seg_start_) / double(std::max<int64_t>(1, seg_end_ - seg_start_));
        double k = min_jerk(u);
        cx = from_x_ + (to_x_ - from_x_) * k;
        cy = from_y_ + (to_y_ - from_y_) * k;
        depth = from_depth_ + (to_depth_ - from_depth_) * k;
        truth_.label = Label::Saccade;
    } else {
        if (pursuit_ && phase_ == Phase::Fixation) { // the target moves; the eye follows it
            const Screen& sc = p_.screen;
            const double lim_x = sc.x_deg(sc.width_px * 0.95), lim_y = sc.y_deg(sc.height_px * 0.95);
            if (std::fabs(fx_ + pv_x_ * dt) > lim_x || std::fabs(fy_ + pv_y_ * dt) > lim_y) pursuit_ = false;
            else {
                fx_ += pv_x_ * dt;
                fy_ += pv_y_ * dt;
                cx = fx_;
                cy = fy_;
            }
        }
        if (p_.mode == ObserverParams::Mode::Random && phase_ == Phase::Fixation) {
            double step = p_.drift_deg_per_s * std::sqrt(std::max(dt, 0.0));
            drift_x_ += step * gauss();
            drift_y_ += step * gauss();
        }
        cx += drift_x_ + p_.tremor_deg * gauss();
        cy += drift_y_ + p_.tremor_deg * gauss();
        if (t < pso_end_) {
            // Damped oscillation along the saccade direction: overshoot, settle.
            double u = double(pso_end_ - t) / (20 * kMs);
            double wob = 0.08 * amp_ * u * std::sin((1 - u) * 2 * kPi * 1.5);
            cx += pso_dir_x_ * wob;
            cy += pso_dir_y_ * wob;
            truth_.label = Label::Pso;
        } else if (pursuit_ && phase_ == Phase::Fixation) {
            truth_.label = Label::Pursuit;
        }
    }
    fill_eyes(cx, cy, depth);

    pupil_phase_ += dt * 2 * kPi * 0.1;
    double pupil = pupil_at(t);
    bool open = phase_ != Phase::Blink;
    if (!open) truth_.label = Label::Blink;
    for (auto& e : truth_.eye) {
        e.open = open;
        e.pupil_mm = open ? pupil : 0;
    }
    truth_.t_ns = t;
    return truth_;
}

double Observer::pupil_at(int64_t t) {
    // Slow drift + tonic load dilation + phasic task-evoked responses + noise.
    double d = p_.pupil_mm + p_.pupil_var_mm * std::sin(pupil_phase_) + 0.3 * p_.pupil_load;
    {
        std::uniform_real_distribution<double> u01(0.0, 1.0);
        std::normal_distribution<double> n01(0.0, 1.0);
        const double rate = 0.25 + 2.75 * std::clamp(p_.pupil_load, 0.0, 1.0);
        while (t >= next_phasic_) {
            phasic_amp_[phasic_n_ % 16] = -0.1 * std::log(1 - u01(pupil_rng_));
            phasic_[phasic_n_++ % 16] = next_phasic_;
            next_phasic_ += static_cast<int64_t>(-std::log(1 - u01(pupil_rng_)) / rate * 1e9) + 1;
        }
        for (int i = 0; i < std::min(phasic_n_, 16); ++i) {
            const double u = double(t - phasic_[i]) * 1e-9;
            if (u < 0 || u > 2.0) continue;
            // Fast rise (50 ms) then exponential decay (300 ms).
            d += phasic_amp_[i] * (u < 0.05 ? u / 0.05 : std::exp(-(u - 0.05) / 0.3));
        }
        d += p_.pupil_noise_mm * n01(pupil_rng_);
    }
    return d;
}

} // namespace fovea::sim

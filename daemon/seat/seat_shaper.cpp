#include "seat_shaper.h"

#include <algorithm>
#include <cmath>

namespace fovea {

SeatShaper::SeatShaper(const SeatConfig& cfg) : cfg_(cfg), washout_(cfg.washout) {
    reset(cfg.axis[0].neutral, cfg.axis[1].neutral);
}

void SeatShaper::reset(double pitch, double roll) {
    const double start[2] = {pitch, roll};
    for (int i = 0; i < 2; ++i) {
        const SeatAxisLimit& a = cfg_.axis[i];
        p_[i] = x_[i] = std::isfinite(start[i]) ? std::clamp(start[i], a.min, a.max) : a.neutral;
        v_[i] = a_[i] = 0;
    }
    mode_ = Mode::Hold;
    washout_.reset();
}

void SeatShaper::apply(const SeatIntent& in) {
    seq_ = in.seq;
    switch (in.kind) {
    case SeatIntent::Target:
        x_[0] = in.v[0], x_[1] = in.v[1];
        mode_ = Mode::Track;
        break;
    case SeatIntent::Neutral:
        x_[0] = cfg_.axis[0].neutral, x_[1] = cfg_.axis[1].neutral;
        mode_ = Mode::Track;
        break;
    case SeatIntent::Stop:
        mode_ = Mode::Hold;
        break;
    case SeatIntent::Cue:
        if (mode_ != Mode::Cue) { // a cue stream starts from a quiet filter, around neutral
            washout_.reset();
            x_[0] = cfg_.axis[0].neutral, x_[1] = cfg_.axis[1].neutral;
        }
        std::copy(in.v, in.v + 3, cue_f_);
        std::copy(in.v + 3, in.v + 6, cue_w_);
        mode_ = Mode::Cue;
        break;
    case SeatIntent::Burst: {
        // Planned at rest by the main thread; re-planned here from the real
        // state, lengthened until it fits the envelope.
        double T = in.duration_s;
        for (int tries = 0; tries < 12; ++tries, T *= 1.2) {
            for (int i = 0; i < 2; ++i) burst_[i].plan(p_[i], v_[i], a_[i], in.v[i], T);
            if (burst_within(cfg_, burst_)) break;
        }
        x_[0] = in.v[0], x_[1] = in.v[1];
        burst_t_ = 0;
        mode_ = burst_within(cfg_, burst_) ? Mode::Burst : Mode::Track; // tracking is always within
        break;
    }
    }
}

// Velocity toward the target along the braking curve v = sqrt(2 a e), plus
// the target's own rate (a moving cue target is followed without lag or
// overshoot), at most the rate limit, changed by at most a dt per step.
void SeatShaper::track(double dt, const double ff[2]) {
    for (int i = 0; i < 2; ++i) {
        const SeatAxisLimit& a = cfg_.axis[i];
        double want = 0;
        if (mode_ != Mode::Hold) {
            const double e = x_[i] - p_[i], land = e / dt;
            if (std::fabs(land) <= a.max_rate && std::fabs(land - v_[i]) <= a.max_accel * dt)
                want = land; // reachable this tick within the limits: land on it
            else
                want = std::clamp(ff[i] + std::copysign(std::min(a.max_rate, std::sqrt(2 * a.max_accel * std::fabs(e))), e),
                                  -a.max_rate, a.max_rate);
        }
        const double prev = v_[i];
        v_[i] += std::clamp(want - v_[i], -a.max_accel * dt, a.max_accel * dt);
        p_[i] += v_[i] * dt;
        enforce(i, dt, prev);
    }
}

// The last line: whatever a mode computed, the setpoint is inside the envelope.
void SeatShaper::enforce(int i, double dt, double prev_v) {
    const SeatAxisLimit& a = cfg_.axis[i];
    if (p_[i] < a.min || p_[i] > a.max) {
        p_[i] = std::clamp(p_[i], a.min, a.max);
        v_[i] = 0;
    }
    v_[i] = std::clamp(v_[i], -a.max_rate, a.max_rate);
    a_[i] = dt > 0 ? (v_[i] - prev_v) / dt : 0;
}

void SeatShaper::step(double dt) {
    if (!(dt > 0)) return;
    switch (mode_) {
    case Mode::Burst: {
        burst_t_ += dt;
        for (int i = 0; i < 2; ++i) {
            const double prev = v_[i];
            burst_[i].eval(burst_t_, p_[i], v_[i], a_[i]);
            enforce(i, dt, prev);
        }
        if (burst_t_ >= burst_[0].duration()) mode_ = Mode::Track; // holds the target, at rest
        return;
    }
    case Mode::Cue: {
        washout_.step(cue_f_, cue_w_, dt);
        const double prev[2] = {x_[0], x_[1]};
        x_[0] = std::clamp(cfg_.axis[0].neutral + washout_.pitch_deg(), cfg_.axis[0].min, cfg_.axis[0].max);
        x_[1] = std::clamp(cfg_.axis[1].neutral + washout_.roll_deg(), cfg_.axis[1].min, cfg_.axis[1].max);
        const double ff[2] = {(x_[0] - prev[0]) / dt, (x_[1] - prev[1]) / dt};
        track(dt, ff);
        return;
    }
    case Mode::Track:
    case Mode::Hold: {
        const double none[2] = {0, 0};
        track(dt, none);
        return;
    }
    }
}

bool SeatShaper::at_neutral(double tol) const {
    return std::fabs(p_[0] - cfg_.axis[0].neutral) <= tol && std::fabs(p_[1] - cfg_.axis[1].neutral) <= tol &&
           std::fabs(v_[0]) < 1e-6 && std::fabs(v_[1]) < 1e-6;
}

bool SeatShaper::moving() const { return std::fabs(v_[0]) > 1e-6 || std::fabs(v_[1]) > 1e-6; }

} // namespace fovea

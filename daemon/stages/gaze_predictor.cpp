#include "gaze_predictor.h"

#include <algorithm>
#include <cmath>

namespace fovea {

namespace {
int samples(double ms, double rate_hz, int lo, int hi) {
    return std::clamp(int(std::lround(ms * 1e-3 * rate_hz)), lo, hi);
}
// Minimum-jerk position profile, 0..1 over tau in 0..1.
double minjerk(double tau) {
    if (tau <= 0) return 0;
    if (tau >= 1) return 1;
    const double t3 = tau * tau * tau;
    return t3 * (10 - 15 * tau + 6 * tau * tau);
}
} // namespace

GazePredictor::GazePredictor(const GazePredictorParams& p) : p_(p) {
    const double r = std::isfinite(p_.rate_hz) && p_.rate_hz > 1 ? std::min(p_.rate_hz, 4000.0) : 500.0;
    p_.rate_hz = r;
    vel_n_ = samples(p_.velocity_ms, r, 1, 16);
    fix_n_ = samples(p_.fixation_ms, r, 1, 64);
    purs_n_ = samples(p_.pursuit_window_ms, r, 3, kRing / 2);
    settle_n_ = samples(p_.settle_ms, r, 0, 64);
    max_sac_n_ = samples(p_.max_saccade_ms, r, 4, kRing / 2);
    for (int g = 0; g < kGrid; ++g) amp_[g] = 0.3 * std::pow(150.0, double(g) / (kGrid - 1)); // 0.3 .. 45 deg
    // The offset rule (speed below offset_fraction of the peak) ends a
    // template saccade at tau_end_, s_end_ of the way: the adaptation of the
    // main sequence compares like with like.
    constexpr int kSteps = 2000;
    double vmax = 0;
    for (int k = 1; k < kSteps; ++k) vmax = std::max(vmax, profile(double(k + 1) / kSteps) - profile(double(k) / kSteps));
    for (int k = kSteps / 4; k < kSteps; ++k) {
        const double v = profile(double(k + 1) / kSteps) - profile(double(k) / kSteps);
        if (v >= vmax * 0.999) continue;
        if (k > kSteps / 4 && v < p_.offset_fraction * vmax && profile(double(k) / kSteps) > 0.5) {
            tau_end_ = double(k) / kSteps;
            s_end_ = profile(tau_end_);
            break;
        }
    }
    reset();
}

void GazePredictor::reset() {
    n_ = slow_start_ = sac_end_ = 0;
    in_saccade_ = false;
    above_ = 0;
    noise_ = 10;
    last_peak_ = 0;
    intercept_ms_ = p_.main_seq_intercept_ms;
    out_ = fovea_gaze_prediction{};
}

const fovea_gaze_prediction& GazePredictor::push(const fovea_gaze_sample& s) {
    const int64_t t = s.h.t_device_ns != FOVEA_TIME_NONE ? s.h.t_device_ns : s.h.t_host_ns;
    const fovea_eye& l = s.eye[FOVEA_EYE_LEFT];
    const fovea_eye& r = s.eye[FOVEA_EYE_RIGHT];
    const bool lv = l.valid & FOVEA_EYE_GAZE, rv = r.valid & FOVEA_EYE_GAZE;
    switch (p_.eye) {
    case GazePredictorParams::Eye::Left: return push(t, l.x_px, l.y_px, lv, s.h.seq);
    case GazePredictorParams::Eye::Right: return push(t, r.x_px, r.y_px, rv, s.h.seq);
    case GazePredictorParams::Eye::Average: break;
    }
    return push(t, 0.5 * (double(l.x_px) + r.x_px), 0.5 * (double(l.y_px) + r.y_px), lv && rv, s.h.seq);
}

const fovea_gaze_prediction& GazePredictor::push(int64_t t_ns, double x_px, double y_px, bool valid, uint64_t seq) {
    out_ = fovea_gaze_prediction{};
    out_.h.type = FOVEA_REC_GAZE_PREDICTION;
    out_.h.size = sizeof(fovea_gaze_prediction);
    out_.h.t_host_ns = t_ns;
    out_.h.t_device_ns = FOVEA_TIME_NONE;
    out_.t0_ns = t_ns;
    out_.saccade_onset_ns = out_.landing_ns = FOVEA_TIME_NONE;
    out_.x_px = out_.y_px = out_.onset_x_px = out_.onset_y_px = out_.landing_x_px = out_.landing_y_px = NAN;
    out_.eye = p_.eye == GazePredictorParams::Eye::Left ? 0 : p_.eye == GazePredictorParams::Eye::Right ? 1 : 2;
    out_.deg_per_px = float(p_.geometry.deg_per_px());
    out_.screen_w_px = float(p_.geometry.width_px);
    out_.screen_h_px = float(p_.geometry.height_px);
    out_.max_horizon_ms = float(p_.max_horizon_ms);
    out_.source_seq = seq;
    out_.profile_exp = float(p_.profile_exp);
    const double x = p_.geometry.x_deg(x_px), y = p_.geometry.y_deg(y_px);
    valid = valid && std::isfinite(x) && std::isfinite(y) && std::fabs(x_px) < 1e6 && std::fabs(y_px) < 1e6;
    // A gap in time (or time going backwards) is as bad as signal loss:
    // velocities across it would be invented.
    if (valid && n_ > 0) {
        const double dt = double(t_ns - at(n_ - 1).t) * 1e-9;
        if (!(dt > 0.25 / p_.rate_hz && dt < 4.0 / p_.rate_hz)) valid = false;
    }
    if (!valid) { // nothing is predicted; the model restarts on the next valid sample
        const double keep = intercept_ms_;
        n_ = slow_start_ = sac_end_ = 0;
        in_saccade_ = false;
        above_ = 0;
        intercept_ms_ = keep; // the observer's main sequence survives a blink
        return out_;
    }
    Slot& s = at(n_);
    s.t = t_ns;
    s.x = x;
    s.y = y;
    ++n_;
    update_velocity();
    s.v = speed_;
    if (in_saccade_) {
        saccade_step();
    } else {
        double thr = std::max(p_.onset_min_dps, p_.onset_noise_factor * noise_);
        if (sac_end_ > 0 && n_ - 1 - sac_end_ < uint64_t(settle_n_)) thr = std::max(thr, 0.5 * last_peak_);
        if (n_ > uint64_t(vel_n_) && speed_ > thr) {
            ++above_;
        } else {
            above_ = 0;
            // Running mean speed of the slow phases (~0.5 s): the noise level.
            noise_ += (speed_ - noise_) / (0.5 * p_.rate_hz);
        }
        if (above_ >= 2 && n_ >= uint64_t(above_) + 1) start_saccade();
    }
    if (in_saccade_) fill_saccade();
    else fill_slow();
    return out_;
}

void GazePredictor::update_velocity() {
    // Backward least-squares slope over the newest vel_n_+1 samples.
    vx_ = vy_ = speed_ = 0;
    const int m = int(std::min<uint64_t>(n_, uint64_t(vel_n_) + 1));
    if (m < 2) return;
    if (!slope(m, vx_, vy_)) return;
    speed_ = std::sqrt(vx_ * vx_ + vy_ * vy_);
}

// Least-squares slope (deg/s) of the newest m samples against time.
bool GazePredictor::slope(int m, double& vx, double& vy) {
    const Slot& c = at(n_ - 1);
    double st = 0, sx = 0, sy = 0, stt = 0, stx = 0, sty = 0;
    for (int j = 0; j < m; ++j) {
        const Slot& o = at(n_ - 1 - j);
        const double t = double(o.t - c.t) * 1e-9;
        st += t; sx += o.x - c.x; sy += o.y - c.y;
        stt += t * t; stx += t * (o.x - c.x); sty += t * (o.y - c.y);
    }
    const double den = stt - st * st / m;
    if (!(den > 0)) return false;
    vx = (stx - st * sx / m) / den;
    vy = (sty - st * sy / m) / den;
    return true;
}

void GazePredictor::start_saccade() {
    in_saccade_ = true;
    sac_on_ = n_ - 1 - uint64_t(above_); // the sample before the first fast one
    // The speed was already rising before it crossed the threshold: walk the
    // onset back down the rising flank to where it leaves the noise, so the
    // elapsed time (and with it the amplitude fit) is not biased.
    const uint64_t lo = n_ > uint64_t(kRing / 2) ? n_ - kRing / 2 : 0;
    while (sac_on_ > lo + 1 && sac_on_ > sac_end_ && at(sac_on_ - 1).v < at(sac_on_).v && at(sac_on_).v > 2 * noise_)
        --sac_on_;
    peak_ = speed_;
    cost_.fill(0);
    best_ = 0;
    best_shift_ = 0;
    for (uint64_t i = sac_on_ + 1; i < n_; ++i) accumulate(i); // every sample since the onset
}

double GazePredictor::profile(double tau) const {
    if (tau <= 0) return 0;
    if (tau >= 1) return 1;
    return minjerk(p_.profile_exp == 1 ? tau : std::pow(tau, p_.profile_exp));
}

void GazePredictor::accumulate(uint64_t i) {
    // Squared residual of sample i's displacement from the detected onset
    // under each candidate (amplitude A with its main-sequence duration D,
    // true onset kShift[k] ms before the detected one):
    //   d = A · (s((e + shift) / D) − s(shift / D)).
    // The fit is very sensitive to the onset: 2 ms late halves the early
    // amplitude estimate of a 20 deg saccade, so the onset is fitted too.
    const Slot& o = at(sac_on_);
    const Slot& q = at(i);
    const double e = double(q.t - o.t) * 1e-6;
    const double d = std::hypot(q.x - o.x, q.y - o.y);
    double best = INFINITY;
    for (int k = 0; k < kShifts; ++k) {
        const double sh = kShiftMs[k];
        for (int g = 0; g < kGrid; ++g) {
            const double dur = p_.main_seq_slope_ms * amp_[g] + intercept_ms_;
            const double r = d - amp_[g] * (profile((e + sh) / dur) - profile(sh / dur));
            double& c = cost_[size_t(k) * kGrid + size_t(g)];
            c += r * r;
            if (c < best) {
                best = c;
                best_ = size_t(g);
                best_shift_ = k;
            }
        }
    }
}

void GazePredictor::saccade_step() {
    accumulate(n_ - 1);
    const bool past_peak = speed_ < peak_;
    peak_ = std::max(peak_, speed_);
    const double thr = std::max(p_.onset_min_dps, p_.onset_noise_factor * noise_);
    const bool slow = speed_ < 0.5 * thr || (past_peak && speed_ < p_.offset_fraction * peak_);
    if (slow || n_ - 1 - sac_on_ >= uint64_t(max_sac_n_) || n_ - sac_on_ >= uint64_t(kRing / 2)) end_saccade();
}

void GazePredictor::end_saccade() {
    const Slot& o = at(sac_on_);
    const Slot& q = at(n_ - 1);
    // The offset rule ended this saccade at about tau_end_ of its duration,
    // s_end_ of its amplitude: scale back to the whole saccade.
    const double a = std::hypot(q.x - o.x, q.y - o.y) / s_end_;
    const double dur = double(q.t - o.t) * 1e-6 / tau_end_;
    // This observer's main sequence: move the intercept toward what the
    // saccade that just ended needed (its amplitude and duration).
    if (a > 1 && dur > 5) {
        const double target = dur - p_.main_seq_slope_ms * a;
        intercept_ms_ = std::clamp(intercept_ms_ + p_.adapt_rate * (target - intercept_ms_), 8.0, 45.0);
    }
    in_saccade_ = false;
    above_ = 0;
    slow_start_ = n_ - 1;
    sac_end_ = n_ - 1;
    last_peak_ = peak_;
}

void GazePredictor::write_position(double x, double y, double vx, double vy) {
    const ViewGeometry& g = p_.geometry;
    out_.x_px = float(g.x_px(x));
    out_.y_px = float(g.y_px(y));
    // d px / d deg at this angle (tan law).
    const double cx = std::cos(x * kDeg), cy = std::cos(y * kDeg);
    out_.vx_px_s = float(vx * kDeg * g.distance_m * g.width_px / g.width_m / (cx * cx));
    out_.vy_px_s = float(vy * kDeg * g.distance_m * g.height_px / g.height_m / (cy * cy));
}

void GazePredictor::fill_saccade() {
    const Slot& o = at(sac_on_);
    const Slot& q = at(n_ - 1);
    const double a = amp_[best_];
    const double dur_ms = p_.main_seq_slope_ms * a + intercept_ms_;
    const double sh = kShiftMs[best_shift_];
    double dx = q.x - o.x, dy = q.y - o.y;
    const double dn = std::hypot(dx, dy);
    if (dn > 1e-9) { dx /= dn; dy /= dn; }
    else { dx = speed_ > 0 ? vx_ / speed_ : 1; dy = speed_ > 0 ? vy_ / speed_ : 0; }
    // What is left of the amplitude after the part covered before the detected onset.
    const double rest = a * (1 - profile(sh / dur_ms));
    write_position(q.x, q.y, vx_, vy_);
    out_.phase = FOVEA_PRED_SACCADE;
    out_.valid = FOVEA_PRED_VALID | FOVEA_PRED_LANDING;
    const int64_t onset = o.t - int64_t(std::llround(sh * 1e6));
    out_.saccade_onset_ns = onset;
    out_.landing_ns = onset + int64_t(std::llround(dur_ms * 1e6));
    out_.onset_x_px = float(p_.geometry.x_px(o.x));
    out_.onset_y_px = float(p_.geometry.y_px(o.y));
    out_.landing_x_px = float(p_.geometry.x_px(o.x + rest * dx));
    out_.landing_y_px = float(p_.geometry.y_px(o.y + rest * dy));
    // Heuristic confidence: the amplitude is poorly determined before the
    // velocity peak (about mid-saccade), well after it.
    const double frac = std::clamp((double(q.t - o.t) * 1e-6 + sh) / dur_ms, 0.0, 1.0);
    out_.confidence = float(0.2 + 0.6 * frac);
    out_.error0_deg = float(0.1 + 0.3 * a * (1 - frac));
    out_.error_rate_deg_s = 0;
}

void GazePredictor::fill_slow() {
    const uint64_t since = n_ - slow_start_;
    const Slot& c = at(n_ - 1);
    if (since >= uint64_t(settle_n_) && n_ >= uint64_t(purs_n_)) {
        // Regression over the pursuit window (slow samples only).
        const int m = int(std::min<uint64_t>({uint64_t(purs_n_), since, n_}));
        double bx = 0, by = 0;
        if (m >= purs_n_) {
            if (slope(m, bx, by)) {
                if (bx * bx + by * by > p_.pursuit_dps * p_.pursuit_dps) {
                    // Position: the newest sample (the fit's value at t0 lags
                    // jerky real pursuit); velocity: the slope.
                    write_position(c.x, c.y, bx, by);
                    out_.phase = FOVEA_PRED_PURSUIT;
                    out_.valid = FOVEA_PRED_VALID;
                    out_.confidence = 0.7f;
                    out_.error0_deg = 0.1f;
                    out_.error_rate_deg_s = float(0.2 * std::sqrt(bx * bx + by * by));
                    return;
                }
            }
        }
    }
    // Fixation: mean of the newest slow samples (only those since landing).
    const int m = int(std::max<uint64_t>(1, std::min<uint64_t>({uint64_t(fix_n_), since, n_})));
    double sx = 0, sy = 0;
    for (int j = 0; j < m; ++j) {
        sx += at(n_ - 1 - j).x;
        sy += at(n_ - 1 - j).y;
    }
    write_position(sx / m, sy / m, 0, 0);
    out_.phase = FOVEA_PRED_FIXATION;
    out_.valid = FOVEA_PRED_VALID;
    out_.confidence = since >= uint64_t(settle_n_) ? 0.9f : 0.6f;
    out_.error0_deg = 0.1f;
    out_.error_rate_deg_s = 0.5f;
}

} // namespace fovea

#include "event_detector.h"

#include <algorithm>
#include <cmath>

namespace fovea {

namespace {
int samples(double ms, double rate_hz, int lo, int hi) {
    return std::clamp(int(std::lround(ms * 1e-3 * rate_hz)), lo, hi);
}
} // namespace

EventDetector::EventDetector(const EventDetectorParams& p) : p_(p) {
    const double r = std::isfinite(p_.rate_hz) && p_.rate_hz > 1 ? std::min(p_.rate_hz, 4000.0) : 500.0;
    m_ = samples(p_.velocity_window_ms / 2, r, 1, 16);
    pso_n_ = samples(p_.max_pso_ms, r, 1, 200);
    pso_quiet_n_ = samples(p_.pso_quiet_ms, r, 1, 50);
    max_sac_n_ = samples(p_.max_saccade_ms, r, 2, 400);
    min_sac_n_ = samples(p_.min_saccade_ms, r, 1, 50);
    min_blink_n_ = samples(p_.min_blink_ms, r, 1, 200);
    blink_pre_n_ = samples(p_.blink_pre_ms, r, 0, 200);
    blink_post_n_ = samples(p_.blink_post_ms, r, 0, 200);
    pursuit_back_n_ = samples(p_.pursuit_back_ms, r, 1, 600);
    pursuit_ahead_n_ = samples(p_.pursuit_ahead_ms, r, 1, 200);
    min_pursuit_n_ = samples(p_.min_pursuit_ms, r, 2, 400);
    // The look-ahead must cover every window that looks forward.
    const int need = m_ + std::max({pso_n_ + 2, pursuit_ahead_n_ + 1, blink_pre_n_ + min_blink_n_}) + 1;
    delay_ = std::clamp(std::max(samples(p_.delay_ms, r, 1, kRing - 64), need), 1, kRing - 64);
    // Fixation vs pursuit is decided as soon as every forward window is
    // covered; the rest of the look-ahead (14 ms at the defaults) is the
    // longest pursuit run that can be merged back into the fixations around it.
    decide_lag_ = std::min(need, delay_);
    min_pursuit_run_n_ = delay_ - decide_lag_;
    hist_cap_ = std::clamp(int(p_.noise_window_s * r), 200, kHist);
    for (int n = 0; n < kRing; ++n) { // pow() once here, not per sample
        const double t_ms = std::max(n, 1) * 1e3 / r;
        const double thr = p_.pursuit_dps * std::pow(p_.pursuit_ref_ms / t_ms, p_.pursuit_exp);
        pursuit_thr2_[n] = float(std::isfinite(thr) ? std::min(thr * thr, 1e30) : 1e30);
    }
    reset();
}

void EventDetector::reset() {
    n_ = emitted_ = decided_ = 0;
    ring_.fill(Slot{});
    hist_.fill(0);
    hist_len_ = hist_head_ = 0;
    since_update_ = 0;
    onset_thr_ = std::max(p_.min_onset_dps, 40.0);
    peak_thr_ = std::max(p_.min_peak_dps, 100.0);
    state_ = State::Idle;
    runs_head_ = runs_len_ = 0;
    in_loss_ = loss_logged_ = false;
    ev_class_ = EyeClass::None;
    slow_start_ = 0;
    prev_slow_ = false;
    pursuit_cache_k_ = UINT64_MAX;
    pursuit_cache_fresh_ = false;
}

void EventDetector::push(const fovea_gaze_sample& s, EventSink& sink) {
    const int64_t t = s.h.t_device_ns != FOVEA_TIME_NONE ? s.h.t_device_ns : s.h.t_host_ns;
    const fovea_eye& l = s.eye[FOVEA_EYE_LEFT];
    const fovea_eye& r = s.eye[FOVEA_EYE_RIGHT];
    const bool lv = l.valid & FOVEA_EYE_GAZE, rv = r.valid & FOVEA_EYE_GAZE;
    switch (p_.eye) {
    case EventDetectorParams::Eye::Left: push(t, l.x_px, l.y_px, lv, sink); break;
    case EventDetectorParams::Eye::Right: push(t, r.x_px, r.y_px, rv, sink); break;
    case EventDetectorParams::Eye::Average:
        push(t, 0.5 * (double(l.x_px) + r.x_px), 0.5 * (double(l.y_px) + r.y_px), lv && rv, sink);
        break;
    }
}

void EventDetector::push(int64_t t_ns, double x_px, double y_px, bool valid, EventSink& sink) {
    const uint64_t i = n_++;
    Slot& s = at(i);
    s = Slot{};
    s.t = t_ns;
    valid = valid && std::isfinite(x_px) && std::isfinite(y_px) && std::fabs(x_px) < 1e6 && std::fabs(y_px) < 1e6;
    if (i > 0 && t_ns <= at(i - 1).t) valid = false; // duplicate/backward time: unusable for velocity
    if (i > 0 && t_ns < at(i - 1).t) s.t = at(i - 1).t; // keep emitted time monotonic
    if (valid) {
        s.px = float(x_px);
        s.py = float(y_px);
        s.x = p_.geometry.x_deg(x_px);
        s.y = p_.geometry.y_deg(y_px);
        s.valid = std::isfinite(s.x) && std::isfinite(s.y);
    }
    track_loss(i, s.valid);
    if (i >= uint64_t(m_)) {
        const uint64_t c = i - m_;
        velocity_at(c);
        classify(c);
    }
    while (n_ - decided_ > uint64_t(decide_lag_)) decide(decided_++);
    while (n_ - emitted_ > uint64_t(delay_)) emit(emitted_++, sink);
}

void EventDetector::flush(EventSink& sink) {
    // Samples whose velocity was never computed keep v = NaN (treated as loss).
    while (decided_ < n_) decide(decided_++);
    while (emitted_ < n_) emit(emitted_++, sink);
    close_event(sink);
}

void EventDetector::track_loss(uint64_t i, bool valid) {
    if (!valid) {
        if (!in_loss_) {
            in_loss_ = true;
            loss_logged_ = false;
            loss_start_ = i;
        }
        if (!loss_logged_ && i + 1 - loss_start_ >= uint64_t(min_blink_n_)) {
            loss_logged_ = true; // blink-length: log it now so look-ahead sees it
            runs_[(runs_head_ + runs_len_) % runs_.size()] = {loss_start_, UINT64_MAX};
            if (runs_len_ < runs_.size()) ++runs_len_;
            else runs_head_ = (runs_head_ + 1) % runs_.size();
        }
        return;
    }
    if (in_loss_ && loss_logged_) runs_[(runs_head_ + runs_len_ - 1) % runs_.size()].end = i;
    in_loss_ = false;
}

void EventDetector::velocity_at(uint64_t c) {
    Slot& s = at(c);
    s.v = NAN;
    if (c < uint64_t(m_)) return;
    // First-derivative Savitzky-Golay (quadratic or linear fit, same weights):
    // v = sum j*x[c+j] / (sum j^2 * dt).
    double sx = 0, sy = 0, sj2 = 0;
    for (int j = -m_; j <= m_; ++j) {
        const Slot& o = at(c + j);
        if (!o.valid) return;
        sx += j * o.x;
        sy += j * o.y;
        sj2 += double(j) * j;
    }
    const double span_s = double(at(c + m_).t - at(c - m_).t) * 1e-9;
    const double nominal = 2 * m_ / p_.rate_hz;
    if (!(span_s > 0.25 * nominal && span_s < 4 * nominal)) return; // gap or clock jump
    const double dt = span_s / (2 * m_);
    s.vx = sx / (sj2 * dt);
    s.vy = sy / (sj2 * dt);
    s.v = std::sqrt(s.vx * s.vx + s.vy * s.vy); // bounded inputs: no hypot needed (and it is slow)
    if (!std::isfinite(s.v)) { s.v = NAN; return; }
    // Sliding speed histogram for the adaptive thresholds.
    const int b = std::min(kBins - 1, int(s.v / kBinDps));
    if (hist_len_ == hist_cap_) {
        --hist_[hist_ring_[hist_head_]];
        hist_ring_[hist_head_] = uint16_t(b);
        hist_head_ = (hist_head_ + 1) % hist_cap_;
    } else {
        hist_ring_[(hist_head_ + hist_len_) % hist_cap_] = uint16_t(b);
        ++hist_len_;
    }
    ++hist_[b];
    if (++since_update_ >= 100) {
        since_update_ = 0;
        update_thresholds();
    }
}

void EventDetector::update_thresholds() {
    // Prefix sums once, then each median / MAD is a binary search.
    static_assert(kBins <= 4096);
    std::array<uint32_t, kBins + 1> cum;
    cum[0] = 0;
    for (int b = 0; b < kBins; ++b) cum[b + 1] = cum[b] + hist_[b];
    auto count = [&](int lo, int hi) { // bins [lo, hi)
        lo = std::clamp(lo, 0, kBins);
        hi = std::clamp(hi, 0, kBins);
        return hi > lo ? cum[hi] - cum[lo] : 0u;
    };
    double pt = p_.peak_start_dps, med = 0, mad = 0;
    for (int it = 0; it < 30; ++it) {
        const int lim = std::clamp(int(pt / kBinDps), 1, kBins);
        const uint32_t n = cum[lim];
        if (n < 100) return; // too little data: keep the current thresholds
        const int mb = int(std::lower_bound(cum.begin() + 1, cum.begin() + lim + 1, (n + 1) / 2) - cum.begin()) - 1;
        int lo = 0, hi = kBins;
        while (lo < hi) { // smallest d with at least half the samples within mb±d
            const int d = (lo + hi) / 2;
            if (count(mb - d, std::min(mb + d + 1, lim)) * 2 >= n) hi = d;
            else lo = d + 1;
        }
        med = (mb + 0.5) * kBinDps;
        mad = std::max(lo, 1) * kBinDps;
        const double next = med + 2 * p_.noise_factor * mad;
        const bool done = std::fabs(next - pt) < 1.0;
        pt = next;
        if (done) break;
    }
    peak_thr_ = std::max(pt, p_.min_peak_dps);
    onset_thr_ = std::max(med + p_.noise_factor * mad, p_.min_onset_dps);
}

void EventDetector::label_range(uint64_t a, uint64_t b, EyeClass c) {
    for (uint64_t k = std::max(a, emitted_); k < b; ++k) at(k).label = c;
}

void EventDetector::classify(uint64_t c) {
    const Slot& sc = at(c);
    const double v = sc.v;
    const bool bad = !std::isfinite(v);
    const double pso_thr = p_.pso_factor * onset_thr_;
    switch (state_) {
    case State::Pso:
        // A stop followed by renewed forward motion is one saccade with a
        // hesitation (coders label it so), not a PSO: the wobble's first lobe
        // runs backwards.
        if (!bad && c - sac_end_ <= uint64_t(pso_quiet_n_ + 1) &&
            sc.vx * dir_x_ + sc.vy * dir_y_ > std::max(onset_thr_, p_.resume_fraction * cand_vmax_)) {
            state_ = State::Candidate;
            return;
        }
        // Faster than the saccade itself: not its wobble, the saccade goes on.
        if (!bad && v > p_.pso_max_ratio * cand_vmax_) {
            state_ = State::Candidate;
            return;
        }
        // Within max_pso after a saccade everything above the PSO threshold is
        // wobble (no new saccade starts that soon); the PSO ends after
        // pso_quiet samples below it, or at the window's end.
        if (!bad && v > pso_thr) {
            pso_last_ = c;
            pso_quiet_ = 0;
        } else {
            ++pso_quiet_;
        }
        if (bad || pso_quiet_ >= pso_quiet_n_ || c - sac_end_ >= uint64_t(pso_n_)) {
            // The last fast sample's velocity spans m_ samples ahead: the
            // wobble moves the eye until then (valid samples only).
            if (pso_last_ > sac_end_) {
                uint64_t stop = pso_last_ + 1;
                for (int j = 0; j < m_ && stop < n_ && at(stop).valid; ++j) ++stop;
                label_range(sac_end_ + 1, stop, EyeClass::Pso);
            }
            state_ = State::Idle;
        }
        return;
    case State::Idle:
        if (!bad && v > onset_thr_) {
            state_ = State::Candidate;
            cand_start_ = c;
            cand_peak_ = v > peak_thr_;
            cand_vmax_ = v;
            dir_x_ = sc.vx / v;
            dir_y_ = sc.vy / v;
        }
        return;
    case State::Candidate: {
        if (bad) { // ran into signal loss: a lid artefact, part of the blink
            label_range(cand_start_, c, EyeClass::Blink);
            state_ = State::Idle;
            return;
        }
        if (v > cand_vmax_) { // direction of the saccade: velocity at its peak so far
            cand_vmax_ = v;
            dir_x_ = sc.vx / v;
            dir_y_ = sc.vy / v;
        }
        cand_peak_ = cand_peak_ || v > peak_thr_;
        // The saccade ends when the eye stops moving forward along its
        // direction (arrival; the PSO wobble reverses) or slows below onset.
        const double forward = sc.vx * dir_x_ + sc.vy * dir_y_;
        const bool arrived = cand_peak_ && forward < p_.offset_fraction * cand_vmax_;
        if (v > onset_thr_ && !arrived && c - cand_start_ < uint64_t(max_sac_n_)) return;
        if (!cand_peak_ || c - cand_start_ < uint64_t(min_sac_n_)) { // noise, not a saccade
            state_ = State::Idle;
            return;
        }
        // Onset: walk back down the rising flank while speed keeps falling.
        uint64_t on = cand_start_;
        while (on > emitted_ + 1 && on + 4 > cand_start_ && std::isfinite(at(on - 1).v) &&
               at(on - 1).v < at(on).v && at(on - 1).v > pso_thr)
            --on;
        // On arrival the saccade ends at its furthest forward sample: the
        // reversal (forward velocity < 0 at c) lies between c - 1 and c + 1,
        // so the position peak is c - 1 or c.
        uint64_t end = c;
        if (arrived) {
            const Slot& prev = at(c - 1);
            if ((sc.x - prev.x) * dir_x_ + (sc.y - prev.y) * dir_y_ > 0) end = c + 1;
        }
        label_range(on, end, EyeClass::Saccade);
        sac_end_ = end - 1;
        pso_last_ = sac_end_;
        pso_quiet_ = 0;
        state_ = State::Pso;
        if (end == c) { // c is the PSO's first sample
            if (v > pso_thr) pso_last_ = c;
            else pso_quiet_ = 1;
        }
        return;
    }
    }
}

void EventDetector::drop_old_runs(uint64_t k) {
    // Runs that ended too long ago to matter for sample k or any later one.
    while (runs_len_ && runs_[runs_head_].end != UINT64_MAX && runs_[runs_head_].end + blink_post_n_ < k) {
        runs_head_ = (runs_head_ + 1) % runs_.size();
        --runs_len_;
    }
}

bool EventDetector::near_blink(uint64_t k) const {
    for (uint32_t j = 0; j < runs_len_; ++j) {
        const LossRun& r = runs_[(runs_head_ + j) % runs_.size()];
        if (k + blink_pre_n_ >= r.start && (r.end == UINT64_MAX || k < r.end + blink_post_n_)) return true;
        if (r.start > k + blink_pre_n_) break;
    }
    return false;
}

bool EventDetector::slow_is_pursuit(uint64_t k) {
    // Regression slope of position over the slow run around k (at most +-h
    // samples, stopping at loss, saccades and PSOs so a catch-up saccade does
    // not count as motion): robust to the per-sample noise of fixations.
    auto slow = [&](const Slot& o) {
        return o.valid && o.label != EyeClass::Saccade && o.label != EyeClass::Pso && o.label != EyeClass::Blink;
    };
    // Back: the run start is tracked at emission (no scan); ahead: scan.
    int hi = 0;
    int lo = int(std::min<uint64_t>(uint64_t(pursuit_back_n_), k - slow_start_));
    while (lo > 0 && k - uint64_t(lo) + kRing <= n_) --lo; // stay inside the ring
    // Ahead only over samples already classified slow: not into a saccade
    // candidate or a pending PSO whose labels are not written yet.
    const uint64_t known = state_ == State::Candidate ? cand_start_
                           : state_ == State::Pso     ? sac_end_ + 1
                                                      : n_ - std::min<uint64_t>(n_, uint64_t(m_));
    while (hi < pursuit_ahead_n_ && k + hi + 1 < known && slow(at(k + hi + 1))) ++hi;
    if (lo + hi < min_pursuit_n_) return false; // too short to tell drift from motion
    const Slot& c = at(k);
    double st = 0, sx = 0, sy = 0, stt = 0, stx = 0, sty = 0;
    // Every stride-th sample: ~24 points fit the slope as well as all of them.
    const int stride = std::max(1, (lo + hi) / 24);
    double n = 0;
    for (int j = -lo; j <= hi; j += stride) {
        const Slot& o = at(k + j);
        n += 1;
        const double t = double(o.t - c.t) * 1e-9;
        st += t;
        sx += o.x - c.x;
        sy += o.y - c.y;
        stt += t * t;
        stx += t * (o.x - c.x);
        sty += t * (o.y - c.y);
    }
    const double den = stt - st * st / n;
    if (!(den > 0)) return false;
    const double bx = (stx - st * sx / n) / den, by = (sty - st * sy / n) / den;
    return bx * bx + by * by > pursuit_thr2_[std::min(lo + hi, kRing - 1)];
}

void EventDetector::decide(uint64_t k) {
    // Fixation or pursuit for a slow sample, min_pursuit_run samples before
    // it is emitted (blink margins and saccade/PSO labels are known by then).
    Slot& s = at(k);
    const EyeClass c = s.label;
    const bool blink = near_blink(k);
    const bool slow_now = s.valid && !blink && c != EyeClass::Saccade && c != EyeClass::Pso && c != EyeClass::Blink;
    if (!(slow_now && prev_slow_)) slow_start_ = k;
    prev_slow_ = slow_now;
    s.slow = EyeClass::None;
    if (blink || c != EyeClass::None || !s.valid) return;
    // The slope over +-h barely changes between neighbours: refit every
    // other sample within a slow run.
    if (!(pursuit_cache_k_ + 1 == k && pursuit_cache_fresh_)) {
        pursuit_cache_ = slow_is_pursuit(k);
        pursuit_cache_fresh_ = true;
    } else {
        pursuit_cache_fresh_ = false;
    }
    pursuit_cache_k_ = k;
    s.slow = pursuit_cache_ ? EyeClass::Pursuit : EyeClass::Fixation;
}

void EventDetector::merge_short_pursuit(uint64_t k) {
    // A pursuit run that starts after a fixation and gives way to fixation
    // again within min_pursuit_run samples is a fragment of one fixation (the
    // slope test flickering at its threshold): merge it into the fixation.
    uint64_t j = k + 1;
    while (j < k + uint64_t(min_pursuit_run_n_) && j < decided_ && at(j).label == EyeClass::None &&
           at(j).slow == EyeClass::Pursuit)
        ++j;
    if (j >= k + uint64_t(min_pursuit_run_n_) || j >= decided_) return;
    const Slot& end = at(j);
    if (end.label != EyeClass::None || end.slow != EyeClass::Fixation) return; // ends in a saccade, blink, loss
    for (uint64_t i = k; i < j; ++i) at(i).slow = EyeClass::Fixation;
}

void EventDetector::emit(uint64_t k, EventSink& sink) {
    Slot& s = at(k);
    // Lid artefacts around a blink-length loss belong to the blink, whatever
    // the velocity rules made of them.
    drop_old_runs(k);
    EyeClass c = s.label;
    if (near_blink(k)) c = EyeClass::Blink;
    else if (c == EyeClass::None && s.valid) {
        if (s.slow == EyeClass::Pursuit && ev_class_ == EyeClass::Fixation) merge_short_pursuit(k);
        c = s.slow == EyeClass::Pursuit ? EyeClass::Pursuit : EyeClass::Fixation;
    }
    s.label = c;
    LabelledSample out;
    out.t_ns = s.t;
    out.x_px = s.px;
    out.y_px = s.py;
    out.x_deg = s.x;
    out.y_deg = s.y;
    out.speed_dps = s.v;
    out.label = c;
    out.index = k;
    sink.on_sample(out);
    event_step(s, k, sink);
}

void EventDetector::close_event(EventSink& sink) {
    if (ev_class_ == EyeClass::None) return;
    fovea_event e{};
    e.h.type = FOVEA_REC_EVENT;
    e.h.size = sizeof(fovea_event);
    e.h.t_host_ns = ev_last_t_;
    e.h.t_device_ns = FOVEA_TIME_NONE;
    e.event_type = uint16_t(ev_class_ == EyeClass::Fixation ? FOVEA_EVENT_FIXATION
                            : ev_class_ == EyeClass::Saccade ? FOVEA_EVENT_SACCADE
                            : ev_class_ == EyeClass::Pso     ? FOVEA_EVENT_PSO
                            : ev_class_ == EyeClass::Blink   ? FOVEA_EVENT_BLINK
                                                             : FOVEA_EVENT_PURSUIT);
    e.phase = FOVEA_PHASE_OFFSET;
    e.eye = p_.eye == EventDetectorParams::Eye::Left ? 0 : p_.eye == EventDetectorParams::Eye::Right ? 1 : 2;
    e.onset_ns = ev_on_;
    e.offset_ns = ev_last_t_;
    e.duration_ms = float(double(ev_last_t_ - ev_on_) * 1e-6);
    const bool pos = ev_n_px_ > 0;
    e.amplitude_deg = pos ? float(std::hypot(ev_x1_ - ev_x0_, ev_y1_ - ev_y0_)) : NAN;
    e.peak_velocity_dps = pos && ev_peak_ > 0 ? float(ev_peak_) : NAN;
    e.centroid_x_px = pos ? float(ev_sum_px_ / ev_n_px_) : NAN;
    e.centroid_y_px = pos ? float(ev_sum_py_ / ev_n_px_) : NAN;
    e.centroid_x_norm = pos ? float(e.centroid_x_px / p_.geometry.width_px) : NAN;
    e.centroid_y_norm = pos ? float(e.centroid_y_px / p_.geometry.height_px) : NAN;
    sink.on_event(e);
    ev_class_ = EyeClass::None;
}

void EventDetector::event_step(const Slot& s, uint64_t, EventSink& sink) {
    if (s.label != ev_class_) {
        close_event(sink);
        if (s.label != EyeClass::None) {
            ev_class_ = s.label;
            ev_on_ = s.t;
            ev_n_ = ev_n_px_ = 0;
            ev_peak_ = 0;
            ev_sum_px_ = ev_sum_py_ = 0;
            fovea_event e{};
            e.h.type = FOVEA_REC_EVENT;
            e.h.size = sizeof(fovea_event);
            e.h.t_host_ns = s.t;
            e.h.t_device_ns = FOVEA_TIME_NONE;
            e.event_type = uint16_t(s.label == EyeClass::Fixation ? FOVEA_EVENT_FIXATION
                                    : s.label == EyeClass::Saccade ? FOVEA_EVENT_SACCADE
                                    : s.label == EyeClass::Pso     ? FOVEA_EVENT_PSO
                                    : s.label == EyeClass::Blink   ? FOVEA_EVENT_BLINK
                                                                   : FOVEA_EVENT_PURSUIT);
            e.phase = FOVEA_PHASE_ONSET;
            e.eye = p_.eye == EventDetectorParams::Eye::Left ? 0 : p_.eye == EventDetectorParams::Eye::Right ? 1 : 2;
            e.onset_ns = s.t;
            e.offset_ns = FOVEA_TIME_NONE;
            e.amplitude_deg = e.peak_velocity_dps = e.duration_ms = NAN;
            e.centroid_x_norm = e.centroid_y_norm = e.centroid_x_px = e.centroid_y_px = NAN;
            if (s.valid) {
                e.centroid_x_px = s.px;
                e.centroid_y_px = s.py;
                e.centroid_x_norm = float(s.px / p_.geometry.width_px);
                e.centroid_y_norm = float(s.py / p_.geometry.height_px);
            }
            sink.on_event(e);
        }
    }
    if (ev_class_ == EyeClass::None) return;
    ++ev_n_;
    ev_last_t_ = s.t;
    if (s.valid) {
        if (ev_n_px_ == 0) {
            ev_x0_ = s.x;
            ev_y0_ = s.y;
        }
        ev_x1_ = s.x;
        ev_y1_ = s.y;
        ev_sum_px_ += s.px;
        ev_sum_py_ += s.py;
        ++ev_n_px_;
        if (std::isfinite(s.v)) ev_peak_ = std::max(ev_peak_, s.v);
    }
}

} // namespace fovea

#include "metrics.h"

#include <algorithm>
#include <cmath>

namespace fovea {

Metrics::Metrics(const MetricsParams& p)
    : p_(p), load_(size_t(std::clamp(p.pupil_window_s * p.pupil_rate_hz, 64.0, 8192.0)) + 1) {
    const size_t cap = load_.max_n();
    pupil_.assign(cap, NAN);
    pupil_t_.assign(cap, 0);
    window_.assign(cap, 0);
    blk_size_ = std::max(1, int(std::lround(p_.input_rate_hz / p_.pupil_rate_hz)));
    reset();
}

void Metrics::reset() {
    ev_head_ = ev_len_ = 0;
    nd_ = md_ = sd2_ = na_ = ma_ = sa2_ = 0;
    pending_fix_ms_ = NAN;
    pu_head_ = pu_len_ = 0;
    blk_sum_ = 0;
    blk_n_ = blk_bad_ = after_blink_ = 0;
    dw_active_ = false;
    last_emit_ = INT64_MIN;
}

KBaseline Metrics::session_k_stats() const {
    KBaseline b;
    b.mu_d_ms = md_;
    b.sd_d_ms = nd_ > 1 ? std::sqrt(sd2_ / (nd_ - 1)) : 0;
    b.mu_a_deg = ma_;
    b.sd_a_deg = na_ > 1 ? std::sqrt(sa2_ / (na_ - 1)) : 0;
    return b;
}

void Metrics::on_event(const fovea_event& e) {
    if (e.phase != FOVEA_PHASE_OFFSET) return;
    const bool fix = e.event_type == FOVEA_EVENT_FIXATION, sac = e.event_type == FOVEA_EVENT_SACCADE;
    if (!fix && !sac) return;
    if (!std::isfinite(e.duration_ms) || e.duration_ms < 0 || e.duration_ms > 1e7) return;
    const float amp = std::isfinite(e.amplitude_deg) && e.amplitude_deg >= 0 && e.amplitude_deg < 360 ? e.amplitude_deg : NAN;
    if (sac && !std::isfinite(amp)) return;
    Ev ev{e.offset_ns, e.event_type, e.duration_ms, amp, NAN};
    if (fix) {
        ++nd_;
        const double d = e.duration_ms - md_;
        md_ += d / nd_;
        sd2_ += d * (e.duration_ms - md_);
        pending_fix_ms_ = e.duration_ms;
    } else {
        ++na_;
        const double d = amp - ma_;
        ma_ += d / na_;
        sa2_ += d * (amp - ma_);
        if (std::isfinite(pending_fix_ms_)) { // K_i of the fixation before this saccade
            const KBaseline b = kb_.valid() ? kb_ : session_k_stats();
            if (b.valid()) ev.k = float((pending_fix_ms_ - b.mu_d_ms) / b.sd_d_ms - (amp - b.mu_a_deg) / b.sd_a_deg);
        }
        pending_fix_ms_ = NAN;
    }
    ev_[(ev_head_ + ev_len_) % kEvents] = ev;
    if (ev_len_ < kEvents) ++ev_len_;
    else ev_head_ = (ev_head_ + 1) % kEvents;
}

void Metrics::on_gaze(int64_t t, double x, double y, bool gv, double pupil, bool pv) {
    gv = gv && std::isfinite(x) && std::isfinite(y) && std::fabs(x) < 180 && std::fabs(y) < 180;
    pv = pv && std::isfinite(pupil) && pupil > 0 && pupil < 100;
    // Dwell: stays while gaze is within the radius of the dwell's start.
    if (gv) {
        if (!dw_active_ || std::hypot(x - dw_x_, y - dw_y_) > p_.dwell_radius_deg || t < dw_start_) {
            dw_active_ = true;
            dw_x_ = x;
            dw_y_ = y;
            dw_start_ = t;
        }
        last_gaze_t_ = std::max(last_gaze_t_, t);
    }
    // Pupil blocks at the analysis rate; a block with any invalid sample, and
    // the two after it (the pupil re-settles after a blink), are dropped.
    if (blk_n_ == 0) blk_t_ = t;
    ++blk_n_;
    if (pv) blk_sum_ += pupil;
    else blk_bad_ = 1;
    if (blk_n_ < blk_size_) return;
    double v = NAN;
    if (blk_bad_) after_blink_ = 2;
    else if (after_blink_ > 0) --after_blink_;
    else v = blk_sum_ / blk_n_;
    const size_t cap = pupil_.size();
    pupil_[(pu_head_ + pu_len_) % cap] = v;
    pupil_t_[(pu_head_ + pu_len_) % cap] = blk_t_;
    if (pu_len_ < cap) ++pu_len_;
    else pu_head_ = (pu_head_ + 1) % cap;
    blk_sum_ = 0;
    blk_n_ = blk_bad_ = 0;
}

bool Metrics::poll(int64_t now, fovea_metrics& out) {
    const int64_t period = int64_t(1e9 / std::max(0.01, p_.update_hz));
    if (last_emit_ != INT64_MIN && now - last_emit_ < period && now >= last_emit_) return false;
    last_emit_ = now;
    compute(now, out);
    return true;
}

void Metrics::compute(int64_t now, fovea_metrics& out) {
    out = fovea_metrics{};
    out.h.type = FOVEA_REC_METRICS;
    out.h.size = sizeof(fovea_metrics);
    out.h.t_host_ns = now;
    out.h.t_device_ns = FOVEA_TIME_NONE;
    const int64_t win = int64_t(p_.window_s * 1e9);
    out.window_ns = win;
    out.concentration = out.fixation_rate_hz = out.fixation_mean_ms = out.saccade_amplitude_deg = NAN;
    out.dwell_ms = out.coefficient_k = out.ipa_hz = out.lhipa = out.pupil_mm = NAN;
    uint32_t valid = 0;
    double nfix = 0, fix_ms = 0, nsac = 0, amp = 0, nk = 0, ksum = 0;
    for (size_t i = 0; i < ev_len_; ++i) {
        const Ev& e = ev_[(ev_head_ + i) % kEvents];
        if (e.t_end < now - win || e.t_end > now) continue;
        if (e.type == FOVEA_EVENT_FIXATION) {
            ++nfix;
            fix_ms += e.duration_ms;
        } else {
            ++nsac;
            amp += e.amplitude_deg;
            if (std::isfinite(e.k)) {
                ++nk;
                ksum += e.k;
            }
        }
    }
    const double w_s = p_.window_s;
    out.fixation_rate_hz = float(nfix / w_s);
    valid |= FOVEA_MET_FIXATION_RATE;
    if (nfix > 0) {
        out.fixation_mean_ms = float(fix_ms / nfix);
        valid |= FOVEA_MET_FIXATION_MEAN;
    }
    if (nsac > 0) {
        out.saccade_amplitude_deg = float(amp / nsac);
        valid |= FOVEA_MET_SACCADE_AMPLITUDE;
    }
    if (nfix + nsac > 0) { // some eye-movement data in the window
        const double travel = amp / w_s;
        out.concentration = float(1.0 / (1.0 + travel / std::max(1e-6, p_.baseline_travel_dps)));
        valid |= FOVEA_MET_CONCENTRATION;
    }
    if (nk > 0) {
        out.coefficient_k = float(ksum / nk);
        valid |= FOVEA_MET_COEFFICIENT_K;
    }
    if (dw_active_ && now - last_gaze_t_ < int64_t(0.5e9)) {
        out.dwell_ms = float(double(std::max<int64_t>(0, last_gaze_t_ - dw_start_)) * 1e-6);
        valid |= FOVEA_MET_DWELL;
    }
    // Pupil window: the valid blocks within pupil_window_s, contiguous.
    const int64_t pwin = int64_t(p_.pupil_window_s * 1e9);
    size_t n = 0;
    int64_t t0 = 0, t1 = 0;
    double psum = 0;
    for (size_t i = 0; i < pu_len_; ++i) {
        const size_t k = (pu_head_ + i) % pupil_.size();
        if (pupil_t_[k] < now - pwin || pupil_t_[k] > now || !std::isfinite(pupil_[k])) continue;
        if (n == 0) t0 = pupil_t_[k];
        t1 = pupil_t_[k];
        window_[n++] = pupil_[k];
        psum += pupil_[k];
    }
    if (n > 0) {
        out.pupil_mm = float(psum / double(n));
        valid |= FOVEA_MET_PUPIL;
    }
    const double dur = double(t1 - t0) * 1e-9;
    if (n >= 64 && dur > 0) {
        const double ipa = load_.ipa(window_.data(), n, dur), lh = load_.lhipa(window_.data(), n, dur);
        if (std::isfinite(ipa)) {
            out.ipa_hz = float(ipa);
            valid |= FOVEA_MET_IPA;
        }
        if (std::isfinite(lh)) {
            out.lhipa = float(lh);
            valid |= FOVEA_MET_LHIPA;
        }
    }
    out.valid = valid;
}

} // namespace fovea

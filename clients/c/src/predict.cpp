// fovea_predict_gaze: evaluates a gaze.predicted record at a requested time
// (the model is documented in fovea_protocol.h and docs/accuracy.md).
#include <cmath>

#include "fovea/fovea.h"

namespace {
double minjerk(double tau) {
    if (tau <= 0) return 0;
    if (tau >= 1) return 1;
    return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}
} // namespace

extern "C" FOVEA_API int fovea_predict_gaze(const fovea_gaze_prediction* p, int64_t t_ns, fovea_gaze_estimate* out) {
    if (!out) return FOVEA_ERR_ARGUMENT;
    *out = fovea_gaze_estimate{};
    out->x_px = out->y_px = out->x_norm = out->y_norm = NAN;
    out->error_deg = NAN;
    if (!p || p->h.type != FOVEA_REC_GAZE_PREDICTION) return FOVEA_ERR_ARGUMENT;
    out->phase = p->phase;
    const double h_ms = double(t_ns - p->t0_ns) * 1e-6;
    out->horizon_ms = float(h_ms);
    const bool finite = std::isfinite(p->x_px) && std::isfinite(p->y_px) && std::isfinite(p->vx_px_s) &&
                        std::isfinite(p->vy_px_s) && p->t0_ns != FOVEA_TIME_NONE;
    if (!(p->valid & FOVEA_PRED_VALID) || !finite || !(h_ms >= 0) || !(h_ms <= p->max_horizon_ms))
        return FOVEA_ERR_NO_DATA;
    double x = p->x_px, y = p->y_px;
    const bool landing = (p->valid & FOVEA_PRED_LANDING) && p->phase == FOVEA_PRED_SACCADE &&
                         std::isfinite(p->landing_x_px) && std::isfinite(p->landing_y_px) &&
                         p->saccade_onset_ns != FOVEA_TIME_NONE && p->landing_ns > p->saccade_onset_ns;
    if (landing) {
        // Remaining share of the profile from t0 to t, applied to the
        // remaining distance from the position at t0 to the landing point.
        const double dur = double(p->landing_ns - p->saccade_onset_ns);
        const double g = std::isfinite(p->profile_exp) && p->profile_exp > 0.05 && p->profile_exp < 20 ? p->profile_exp : 1.0;
        const double s0 = minjerk(std::pow(std::fmax(0.0, double(p->t0_ns - p->saccade_onset_ns) / dur), g));
        const double s1 = minjerk(std::pow(std::fmax(0.0, double(t_ns - p->saccade_onset_ns) / dur), g));
        const double f = s0 < 1 ? (s1 - s0) / (1 - s0) : 1.0;
        x += f * (p->landing_x_px - p->x_px);
        y += f * (p->landing_y_px - p->y_px);
    } else if (p->phase == FOVEA_PRED_PURSUIT) {
        x += p->vx_px_s * h_ms * 1e-3;
        y += p->vy_px_s * h_ms * 1e-3;
    }
    out->x_px = float(x);
    out->y_px = float(y);
    if (p->screen_w_px > 0 && p->screen_h_px > 0) {
        out->x_norm = float(x / p->screen_w_px);
        out->y_norm = float(y / p->screen_h_px);
    }
    const double fall = p->max_horizon_ms > 0 ? 1 - h_ms / p->max_horizon_ms : 0;
    out->confidence = float(std::fmax(0.0, std::fmin(1.0, p->confidence * fall)));
    out->error_deg = float(p->error0_deg + p->error_rate_deg_s * h_ms * 1e-3);
    out->valid = 1;
    return FOVEA_OK;
}

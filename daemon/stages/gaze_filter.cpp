#include "gaze_filter.h"

#include <cmath>

namespace fovea {

AxisFilter::AxisFilter(const GazeFilterParams& p)
    : kind_(p.kind), one_euro_(p.one_euro), ma_(p.moving_average_n), kalman_(p.kalman),
      stampe_(p.stampe_stages) {}

double AxisFilter::operator()(double x, double t) {
    switch (kind_) {
    case FilterKind::OneEuro: return one_euro_(x, t);
    case FilterKind::MovingAverage: return ma_(x, t);
    case FilterKind::Kalman: return kalman_(x, t);
    case FilterKind::Stampe: return stampe_(x, t);
    case FilterKind::None: break;
    }
    return x;
}

void AxisFilter::reset() {
    one_euro_.reset();
    ma_.reset();
    kalman_.reset();
    stampe_.reset();
}

GazeFilter::GazeFilter(const GazeFilterParams& p) : p_(p), f_{AxisFilter(p), AxisFilter(p), AxisFilter(p), AxisFilter(p)} {}

void GazeFilter::reset() {
    for (auto& f : f_) f.reset();
}

void GazeFilter::push(const fovea_gaze_sample& in, fovea_gaze_sample& out) {
    out = in;
    out.source_seq = in.h.seq;
    const int64_t tn = in.h.t_device_ns != FOVEA_TIME_NONE ? in.h.t_device_ns : in.h.t_host_ns;
    const double t = double(tn) * 1e-9;
    const ViewGeometry& g = p_.geometry;
    for (int e = 0; e < 2; ++e) {
        const fovea_eye& ie = in.eye[e];
        fovea_eye& oe = out.eye[e];
        AxisFilter& fx = f_[2 * e];
        AxisFilter& fy = f_[2 * e + 1];
        const bool ok = (ie.valid & FOVEA_EYE_GAZE) && std::isfinite(ie.x_px) && std::isfinite(ie.y_px) &&
                        std::fabs(ie.x_px) < 1e7f && std::fabs(ie.y_px) < 1e7f;
        if (!ok) {
            fx.reset();
            fy.reset();
            oe.valid &= ~FOVEA_EYE_GAZE;
            oe.x_px = oe.y_px = oe.x_norm = oe.y_norm = NAN;
            continue;
        }
        const double xd = fx(g.x_deg(ie.x_px), t);
        const double yd = fy(g.y_deg(ie.y_px), t);
        const double xp = g.x_px(xd), yp = g.y_px(yd);
        if (!std::isfinite(xp) || !std::isfinite(yp)) { // cannot happen for |deg| < 90; belt and braces
            fx.reset();
            fy.reset();
            continue;
        }
        oe.x_px = float(xp);
        oe.y_px = float(yp);
        oe.x_norm = float(xp / g.width_px);
        oe.y_norm = float(yp / g.height_px);
    }
}

} // namespace fovea

#include "one_euro.h"

namespace fovea {

double OneEuro::alpha(double cutoff_hz, double freq_hz) {
    const double tau = 1.0 / (2.0 * M_PI * cutoff_hz);
    const double te = 1.0 / freq_hz;
    return 1.0 / (1.0 + tau / te);
}

double OneEuro::operator()(double x, double t) {
    if (!std::isfinite(x) || !std::isfinite(t)) {
        reset();
        return x;
    }
    if (!primed_) {
        primed_ = true;
        x_prev_ = x;
        dx_prev_ = 0;
        t_prev_ = t;
        return x;
    }
    if (t > t_prev_) {
        const double f = 1.0 / (t - t_prev_);
        if (std::isfinite(f)) freq_ = f; // denormal steps would give inf
    }
    t_prev_ = std::fmax(t, t_prev_);
    const double dx = (x - x_prev_) * freq_;
    const double ad = alpha(p_.dcutoff_hz, freq_);
    const double edx = ad * dx + (1 - ad) * dx_prev_;
    const double fc = p_.mincutoff_hz + p_.beta * std::fabs(edx);
    const double a = alpha(fc, freq_);
    const double y = a * x + (1 - a) * x_prev_;
    if (!std::isfinite(y) || !std::isfinite(edx)) { // overflow on huge input: restart from x
        reset();
        return (*this)(x, t);
    }
    x_prev_ = y;
    dx_prev_ = edx;
    return y;
}

} // namespace fovea

#include "filters.h"

#include <algorithm>
#include <cmath>

namespace fovea {

MovingAverage::MovingAverage(size_t n) : n_(std::clamp<size_t>(n, 1, kMax)) {}

void MovingAverage::reset() { head_ = count_ = 0; }

double MovingAverage::operator()(double x, double t_s) {
    if (!std::isfinite(x) || !std::isfinite(t_s) || std::fabs(x) > 1e150) {
        reset();
        return x;
    }
    buf_[head_] = x;
    head_ = (head_ + 1) % n_;
    if (count_ < n_) ++count_;
    // Re-add the window (n <= 64): exact, so no running-sum drift or residue
    // from huge past values, and cheap.
    double sum = 0;
    for (size_t i = 0; i < count_; ++i) sum += buf_[i];
    return sum / double(count_);
}

template <class T>
void KalmanCV<T>::reset() {
    primed_ = false;
    x_ = v_ = pxv_ = 0;
    pxx_ = pvv_ = 0;
    dt_ = T(1) / T(p_.rate_hz > 0 ? p_.rate_hz : 500);
}

template <class T>
T KalmanCV<T>::operator()(T z, T t) {
    if (!std::isfinite(z) || !std::isfinite(t) || std::fabs(z) > T(1e30)) {
        reset();
        return z;
    }
    if (!primed_) {
        primed_ = true;
        x_ = z;
        v_ = 0;
        pxx_ = T(p_.r);
        pxv_ = 0;
        pvv_ = T(1e4); // velocity unknown: wide prior
        t_ = t;
        return z;
    }
    T dt = t - t_;
    if (dt > T(p_.max_gap_s)) { // long gap: the old state says nothing now
        reset();
        return (*this)(z, t);
    }
    if (dt > T(1e-7)) dt_ = dt; // zero, tiny or backward steps keep the last dt
    t_ = std::max(t, t_);
    const T q = T(p_.q), r = T(p_.r), d = dt_;
    // Predict: x += v dt; P = F P F' + Q (white-acceleration model).
    x_ += v_ * d;
    const T pxx = pxx_ + 2 * d * pxv_ + d * d * pvv_ + q * d * d * d / 3;
    const T pxv = pxv_ + d * pvv_ + q * d * d / 2;
    const T pvv = pvv_ + q * d;
    // Update with the position measurement.
    const T s = pxx + r;
    const T kx = pxx / s, kv = pxv / s;
    const T innov = z - x_;
    x_ += kx * innov;
    v_ += kv * innov;
    pxx_ = (1 - kx) * pxx;
    pxv_ = (1 - kx) * pxv;
    pvv_ = pvv - kv * pxv;
    if (!std::isfinite(x_) || !std::isfinite(v_) || !std::isfinite(pvv_)) {
        reset();
        return (*this)(z, t);
    }
    return x_;
}

template class KalmanCV<float>;
template class KalmanCV<double>;

double StampeFilter::operator()(double x, double) {
    if (!std::isfinite(x)) {
        reset();
        return x;
    }
    // Shift the window; w_[3] is the newest sample.
    w_[0] = w_[1];
    w_[1] = w_[2];
    w_[2] = w_[3];
    w_[3] = x;
    if (n_ < 4) ++n_;
    auto nearer = [](double v, double a, double b) { return std::fabs(v - a) <= std::fabs(v - b) ? a : b; };
    // Stage 1 on (w1, w2, w3): fix w2 if it is a strict extremum.
    if (n_ >= 3) {
        double& m = w_[2];
        const double a = w_[1], b = w_[3];
        if ((m > a && m > b) || (m < a && m < b)) m = nearer(m, a, b);
    }
    if (stages_ == 1) return n_ >= 2 ? w_[2] : x;
    // Stage 2 on (w0, w1, w2, w3): a two-sample spike w1,w2 beyond both ends.
    if (n_ >= 4) {
        const double a = w_[0], b = w_[3];
        const bool up = w_[1] > a && w_[1] > b && w_[2] > a && w_[2] > b;
        const bool down = w_[1] < a && w_[1] < b && w_[2] < a && w_[2] < b;
        if (up || down) {
            w_[1] = nearer(w_[1], a, b);
            w_[2] = nearer(w_[2], a, b);
        }
    }
    return n_ >= 3 ? w_[1] : x;
}

} // namespace fovea

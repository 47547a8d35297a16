#include "pupil_load.h"

#include <cmath>

#include "wavelet.h"

namespace fovea {

PupilLoad::PupilLoad(size_t max_n) : max_n_(max_n), a_(max_n + 1), b_(max_n + 1), c_(max_n + 1) {}

namespace {
bool usable(const double* d, size_t n, size_t max_n, double duration_s) {
    if (n < 64 || n > max_n || !(duration_s > 0) || !std::isfinite(duration_s)) return false;
    for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(d[i]) || std::fabs(d[i]) > 1e6) return false;
    return true;
}
} // namespace

double PupilLoad::ipa(const double* d, size_t n, double duration_s) {
    if (!usable(d, n, max_n_, duration_s)) return NAN;
    const size_t m = downcoef_detail(d, n, 2, a_.data(), b_.data()); // cD2
    for (size_t i = 0; i < m; ++i) b_[i] /= 2.0;                     // 1/sqrt(2^2)
    modmax(b_.data(), m, c_.data());
    const double lam = universal_threshold(c_.data(), m);
    size_t count = 0;
    for (size_t i = 0; i < m; ++i) count += std::fabs(c_[i]) >= lam && c_[i] != 0; // hard threshold
    return double(count) / duration_s;
}

double PupilLoad::lhipa(const double* d, size_t n, double duration_s) {
    if (!usable(d, n, max_n_, duration_s)) return NAN;
    const size_t maxlevel = dwt_max_level(n, 32);
    const size_t hif = 1, lof = maxlevel / 2;
    if (lof < 1) return NAN;
    // cD_H into c_, cD_L into b_ (a_ is the scratch of downcoef).
    const size_t mh = downcoef_detail(d, n, hif, a_.data(), c_.data());
    const double nh = 1.0 / std::sqrt(double(1u << hif));
    for (size_t i = 0; i < mh; ++i) c_[i] *= nh;
    const size_t ml = downcoef_detail(d, n, lof, a_.data(), b_.data());
    const double nl = 1.0 / std::sqrt(double(1u << lof));
    const size_t ratio = size_t(1) << (lof - hif);
    for (size_t i = 0; i < ml; ++i) {
        const double h = c_[std::min(mh - 1, ratio * i)];
        // Quantised or constant pupil data give h = 0: guard the division.
        const double hh = std::fabs(h) > 1e-12 ? h : (h < 0 ? -1e-12 : 1e-12);
        b_[i] = b_[i] * nl / hh;
    }
    modmax(b_.data(), ml, a_.data());
    const double lam = universal_threshold(a_.data(), ml);
    size_t count = 0;
    for (size_t i = 0; i < ml; ++i) count += a_[i] != 0 && a_[i] <= lam; // pywt mode "less": keep <= lambda
    return double(count) / duration_s;
}

} // namespace fovea

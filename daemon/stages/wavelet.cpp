#include "wavelet.h"

#include <algorithm>
#include <cmath>

namespace fovea {

namespace {
// Symlet 16 decomposition filters (Daubechies' least-asymmetric wavelet, 32
// taps), as PyWavelets' Wavelet('sym16').dec_lo / dec_hi.
const std::array<double, 32> kSym16Lo = {
    6.230006701220761e-06, -3.113556407621969e-06, -0.00010943147929529757, 2.8078582128442894e-05,
    0.0008523547108047095, -0.0001084456223089688, -0.0038809122526038786, 0.0007182119788317892,
    0.012666731659857348, -0.0031265171722710075, -0.031051202843553064, 0.004869274404904607,
    0.032333091610663785, -0.06698304907021778, -0.034574228416972504, 0.39712293362064416,
    0.7565249878756971, 0.47534280601152273, -0.054040601387606135, -0.15959219218520598,
    0.03072113906330156, 0.07803785290341991, -0.003510275068374009, -0.024952758046290123,
    0.001359844742484172, 0.0069377611308027096, -0.00022211647621176323, -0.0013387206066921965,
    3.656592483348223e-05, 0.00016545679579108483, -5.396483179315242e-06, -1.0797982104319795e-05};
const std::array<double, 32> kSym16Hi = {
    1.0797982104319795e-05, -5.396483179315242e-06, -0.00016545679579108483, 3.656592483348223e-05,
    0.0013387206066921965, -0.00022211647621176323, -0.0069377611308027096, 0.001359844742484172,
    0.024952758046290123, -0.003510275068374009, -0.07803785290341991, 0.03072113906330156,
    0.15959219218520598, -0.054040601387606135, -0.47534280601152273, 0.7565249878756971,
    -0.39712293362064416, -0.034574228416972504, 0.06698304907021778, 0.032333091610663785,
    -0.004869274404904607, -0.031051202843553064, 0.0031265171722710075, 0.012666731659857348,
    -0.0007182119788317892, -0.0038809122526038786, 0.0001084456223089688, 0.0008523547108047095,
    -2.8078582128442894e-05, -0.00010943147929529757, 3.113556407621969e-06, 6.230006701220761e-06};
} // namespace

size_t dwt_per(const double* x, size_t n, bool detail, double* out) {
    // PyWavelets 'periodization' mode: the signal is periodic (an odd length
    // is first extended by repeating its last sample); output ceil(n/2).
    const auto& h = detail ? kSym16Hi : kSym16Lo;
    const size_t F = h.size();
    const size_t np = n + (n & 1), m = np / 2;
    auto at = [&](long i) {
        long k = i % long(np);
        if (k < 0) k += long(np);
        return size_t(k) < n ? x[k] : x[n - 1];
    };
    for (size_t o = 0; o < m; ++o) {
        double s = 0;
        for (size_t j = 0; j < F; ++j) s += h[j] * at(long(2 * o + 1) - long(j) + long(F / 2) - 1);
        out[o] = s;
    }
    return m;
}

size_t dwt_max_level(size_t n, size_t filter_len) {
    if (filter_len < 2 || n < filter_len - 1) return 0;
    return size_t(std::floor(std::log2(double(n) / double(filter_len - 1))));
}

size_t downcoef_detail(const double* x, size_t n, size_t level, double* work, double* out) {
    // level-1 approximations, then the detail at `level`; work holds >= n.
    if (level == 0 || n < 2) return 0;
    const double* src = x;
    size_t len = n;
    for (size_t l = 1; l < level; ++l) {
        len = dwt_per(src, len, false, out);
        std::copy(out, out + len, work);
        src = work;
    }
    return dwt_per(src, len, true, out);
}

void modmax(const double* d, size_t n, double* t) {
    // Duchowski et al.'s listing, including its right-boundary quirk (the right
    // neighbour is used only for i < n - 2), for comparability with published IPA.
    for (size_t i = 0; i < n; ++i) {
        const double oo = std::fabs(d[i]);
        const double ll = i >= 1 ? std::fabs(d[i - 1]) : oo;
        const double rr = i + 2 < n ? std::fabs(d[i + 1]) : oo;
        t[i] = (ll <= oo && oo >= rr && (ll < oo || oo > rr)) ? oo : 0.0;
    }
}

double universal_threshold(const double* t, size_t n) {
    if (n < 2) return 0;
    double m = 0, v = 0;
    for (size_t i = 0; i < n; ++i) m += t[i];
    m /= double(n);
    for (size_t i = 0; i < n; ++i) v += (t[i] - m) * (t[i] - m);
    return std::sqrt(v / double(n)) * std::sqrt(2.0 * std::log2(double(n)));
}

} // namespace fovea

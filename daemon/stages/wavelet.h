// The pieces of PyWavelets that IPA/LHIPA (Duchowski et al. 2018/2020) use:
// single-level sym16 DWT in periodization mode, downcoef('d', ..., level),
// dwt_max_level, the listing's modulus-maxima and the universal threshold.
// All work in caller-provided buffers (no allocation).
#pragma once

#include <array>
#include <cstddef>

namespace fovea {

// One level: approximation (detail=false) or detail coefficients of x[0..n),
// written to out (ceil(n/2) values). Returns the output length.
size_t dwt_per(const double* x, size_t n, bool detail, double* out);
size_t dwt_max_level(size_t n, size_t filter_len = 32);
// Detail coefficients at `level` (pywt.downcoef('d', x, 'sym16', 'per', level)).
// work and out must hold n values each. Returns the output length.
size_t downcoef_detail(const double* x, size_t n, size_t level, double* work, double* out);
void modmax(const double* d, size_t n, double* t);
// std(t) * sqrt(2 log2 n) (population SD, zeros included), as the listing.
double universal_threshold(const double* t, size_t n);

} // namespace fovea

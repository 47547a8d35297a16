// Pupil-based cognitive load over one window of blink-free pupil diameters:
//   IPA   (Duchowski et al., CHI 2018): rate (Hz) of level-2 sym16 detail
//         modulus maxima above the universal threshold; rises with load.
//   LHIPA (Duchowski et al., CHI 2020): rate of modulus maxima of the
//         low/high detail ratio kept *below* the threshold; falls with load.
// Both follow the papers' listings (PyWavelets semantics, see wavelet.h), so
// they depend on the sampling rate and window length: compare values only
// at a fixed analysis rate and window (Metrics resamples to one).
#pragma once

#include <cstddef>
#include <vector>

namespace fovea {

class PupilLoad {
public:
    explicit PupilLoad(size_t max_n = 4096);
    // d: n pupil diameters, duration_s: time from the first to the last.
    // Returns NaN for windows too short for the wavelet (n < 64) or bad input.
    double ipa(const double* d, size_t n, double duration_s);
    double lhipa(const double* d, size_t n, double duration_s);
    size_t max_n() const { return max_n_; }

private:
    size_t max_n_;
    std::vector<double> a_, b_, c_; // work buffers, sized once
};

} // namespace fovea

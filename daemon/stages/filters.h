// Online gaze filters, alternatives to the 1€ filter (one_euro.h). Each is a
// per-axis, causal, allocation-free filter with the call shape
//   double operator()(double x, double t_s)   and   void reset()
// Non-finite x or t resets the filter and passes x through (the caller marks
// the sample invalid); the next finite sample restarts it, so recovery takes
// one sample. GazeFilter (gaze_filter.h) applies one of them per eye and axis.
#pragma once

#include <array>
#include <cstddef>

namespace fovea {

// Boxcar mean of the last n samples (n <= kMax). Delay (n-1)/2 samples.
class MovingAverage {
public:
    static constexpr size_t kMax = 64;
    explicit MovingAverage(size_t n = 8);
    double operator()(double x, double t_s);
    void reset();

private:
    std::array<double, kMax> buf_{};
    size_t n_, head_ = 0, count_ = 0;
};

// Constant-velocity Kalman filter (Komogortsev & Khan 2007 state model).
// q: white-acceleration spectral density (unit^2/s^3); r: measurement
// variance (unit^2). dt comes from the timestamps; a zero or backward step
// keeps the last dt, a gap longer than max_gap_s restarts.
struct KalmanParams {
    double q = 1000;
    double r = 0.04;
    double rate_hz = 500;
    double max_gap_s = 0.1;
};

template <class T>
class KalmanCV {
public:
    explicit KalmanCV(const KalmanParams& p = {}) : p_(p) { reset(); }
    T operator()(T x, T t_s);
    void reset();
    T velocity() const { return v_; }

private:
    KalmanParams p_;
    T x_ = 0, v_ = 0, pxx_ = 0, pxv_ = 0, pvv_ = 0, t_ = 0, dt_ = 0;
    bool primed_ = false;
};

// Stampe (1993) heuristic spike filter, the EyeLink STD (stage 1) and EXTRA
// (stages 1+2) filter. Stage 1 replaces a one-sample strict local extremum
// by the nearer neighbour; stage 2 does the same for a two-sample plateau
// spike (x1,x2 both above or both below x0 and x3). Causal: the output lags
// the input by 1 (stage 1) or 2 (both) samples; the first samples pass through.
class StampeFilter {
public:
    explicit StampeFilter(int stages = 2) : stages_(stages < 2 ? 1 : 2) {}
    double operator()(double x, double t_s);
    void reset() { n_ = 0; }
    int delay_samples() const { return stages_; }

private:
    int stages_;
    std::array<double, 4> w_{}; // w_[0] oldest
    int n_ = 0;
};

} // namespace fovea

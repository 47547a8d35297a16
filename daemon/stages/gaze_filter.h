// Stage: raw gaze -> filtered gaze.
//   input : fovea_gaze_sample (FOVEA_REC_GAZE), eye[e].x_px/y_px valid when
//           eye[e].valid & FOVEA_EYE_GAZE; time from h.t_device_ns when set,
//           else h.t_host_ns.
//   output: fovea_gaze_sample (the segment stamps h.type = FOVEA_REC_GAZE_FILTERED
//           and seq); a copy of the input with x_px, y_px, x_norm, y_norm
//           filtered per eye and axis in degrees of visual angle, and
//           source_seq = input h.seq. An eye without valid gaze resets its
//           filters and is copied unchanged (valid bit stays clear), so
//           nothing non-finite is published and the first good sample after
//           a blink passes through unfiltered (recovery: 1 sample).
// The default is the 1€ filter with the parameters chosen in docs/accuracy.md.
#pragma once

#include <array>

#include "filters.h"
#include "fovea_protocol.h"
#include "foundation/geometry.h"
#include "one_euro.h"

namespace fovea {

enum class FilterKind { None, OneEuro, MovingAverage, Kalman, Stampe };

struct GazeFilterParams {
    FilterKind kind = FilterKind::OneEuro;
    OneEuroParams one_euro{0.5, 0.5, 1.0, 500.0}; // mincutoff Hz, beta 1/deg, dcutoff, rate (docs/accuracy.md)
    size_t moving_average_n = 8;
    KalmanParams kalman{};
    int stampe_stages = 2;
    ViewGeometry geometry{};
};

// One scalar filter of the configured kind (a small tagged union, no heap).
class AxisFilter {
public:
    explicit AxisFilter(const GazeFilterParams& p);
    double operator()(double x, double t_s);
    void reset();

private:
    FilterKind kind_;
    OneEuro one_euro_;
    MovingAverage ma_;
    KalmanCV<double> kalman_;
    StampeFilter stampe_;
};

class GazeFilter {
public:
    explicit GazeFilter(const GazeFilterParams& p = {});
    void push(const fovea_gaze_sample& in, fovea_gaze_sample& out);
    void reset();
    const GazeFilterParams& params() const { return p_; }

private:
    GazeFilterParams p_;
    std::array<AxisFilter, 4> f_; // left x, left y, right x, right y
};

} // namespace fovea

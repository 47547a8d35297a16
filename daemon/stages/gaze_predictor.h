// Stage: gaze predicted at display time (latency hiding).
//   input : one gaze stream, pushed per sample (no look-ahead: a prediction
//           is due the moment a sample arrives): push(const fovea_gaze_sample&)
//           or push(t_ns, x_px, y_px, valid).
//   output: one fovea_gaze_prediction per input sample: the model state at
//           t0 = the sample's time. A client evaluates it at its scan-out time
//           with fovea_predict_gaze (libfovea), or the C++/Python equivalents.
// Model (docs/accuracy.md "Gaze at display time"):
//   - saccade onset: causal speed (backward regression over velocity_ms)
//     above max(onset_min_dps, onset_noise_factor · running mean speed of the
//     slow phases), on two samples in a row, walked back down the rising flank;
//   - saccade landing: amplitude A and true onset (0-4 ms before the
//     detected one) fitted by least squares to every displacement since the
//     onset, against a minimum-jerk profile whose duration follows the main
//     sequence D = main_seq_slope · A + intercept (the intercept adapts to
//     this observer after each saccade); landing = the rest of A along the
//     current displacement, at onset + D (Arabadzhiyska et al. 2017's
//     velocity-profile idea);
//   - fixation: position = mean of the slow samples over the last
//     fixation_ms (default: the newest sample only), velocity 0;
//   - pursuit: regression over the last pursuit_window_ms of slow samples
//     with slope above pursuit_dps: position = the newest sample, velocity =
//     slope; the client extrapolates linearly.
//   - invalid input: the record is marked invalid and the model restarts
//     (never extrapolated across signal loss).
// Allocation-free and deterministic; bounded memory (fixed ring).
#pragma once

#include <array>
#include <cstdint>

#include "fovea_protocol.h"
#include "foundation/geometry.h"

namespace fovea {

struct GazePredictorParams {
    ViewGeometry geometry{};
    enum class Eye { Left, Right, Average } eye = Eye::Average;
    double rate_hz = 500;
    double velocity_ms = 4;          // backward regression for the current velocity
    double onset_min_dps = 40;
    double onset_noise_factor = 6;
    double offset_fraction = 0.25;   // saccade over when speed < this · its peak (after the peak)
    double max_saccade_ms = 150;
    double settle_ms = 20;           // after landing: fixation on the samples since landing only,
                                     // and a new onset needs half the last peak speed (PSO wobble)
    double fixation_ms = 2;          // 1 sample at 500 Hz: averaging lags the drift more than it removes noise (CV)
    double pursuit_window_ms = 120;
    double pursuit_dps = 12;         // CV: slower "pursuit" over 120 ms is mostly drift on real data
    double profile_exp = 1;          // saccade profile minjerk(tau^exp): < 1 = faster rise than minimum jerk
    double main_seq_slope_ms = 2.2;  // ms per degree
    double main_seq_intercept_ms = 21;
    double adapt_rate = 0.1;         // intercept update per saccade (0: fixed)
    double max_horizon_ms = 100;
};

class GazePredictor {
public:
    explicit GazePredictor(const GazePredictorParams& p = {});
    const fovea_gaze_prediction& push(const fovea_gaze_sample& s);
    const fovea_gaze_prediction& push(int64_t t_ns, double x_px, double y_px, bool valid, uint64_t source_seq = 0);
    const fovea_gaze_prediction& last() const { return out_; }
    void reset();
    double intercept_ms() const { return intercept_ms_; }

private:
    static constexpr int kRing = 256;
    static constexpr int kGrid = 64; // amplitude grid, log-spaced 0.3 .. 45 deg
    static constexpr int kShifts = 3; // true onset this many ms before the detected one:
    static constexpr double kShiftMs[kShifts] = {0, 2, 4};
    struct Slot {
        int64_t t = 0;
        double x = 0, y = 0; // deg
        double v = 0;        // causal speed, deg/s
    };
    Slot& at(uint64_t i) { return ring_[i % kRing]; }
    void update_velocity();
    bool slope(int m, double& vx, double& vy);
    void start_saccade();
    void saccade_step();
    void end_saccade();
    void fill_slow();
    void fill_saccade();
    void write_position(double x_deg, double y_deg, double vx_dps, double vy_dps);

    GazePredictorParams p_;
    int vel_n_ = 2, fix_n_ = 6, purs_n_ = 30, settle_n_ = 10, max_sac_n_ = 75;
    std::array<Slot, kRing> ring_{};
    uint64_t n_ = 0;          // valid samples since the last restart
    uint64_t slow_start_ = 0; // first sample of the current slow phase
    double vx_ = 0, vy_ = 0, speed_ = 0, noise_ = 10;
    int above_ = 0;
    bool in_saccade_ = false;
    uint64_t sac_on_ = 0;     // sample index of the onset
    double peak_ = 0, last_peak_ = 0; // speed peak of this saccade, of the last one
    uint64_t sac_end_ = 0;    // sample index where the last saccade ended
    double intercept_ms_ = 21;
    double tau_end_ = 1, s_end_ = 1; // where the offset rule ends a template saccade, and how far it got
    std::array<double, kGrid> amp_{};
    std::array<double, size_t(kGrid) * kShifts> cost_{};
    int best_shift_ = 0;
    double profile(double tau) const;
    void accumulate(uint64_t i);
    size_t best_ = 0;
    fovea_gaze_prediction out_{};
};

} // namespace fovea

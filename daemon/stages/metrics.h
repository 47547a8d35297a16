// Stage: derived metrics over sliding windows, published on the metrics stream.
//   input : on_event(fovea_event)       OFFSET events of the EventDetector
//           on_gaze(t_ns, x_deg, y_deg, gaze_valid, pupil_mm, pupil_valid)
//                                        every sample (cyclopean or one eye;
//                                        the EventDetector's LabelledSample
//                                        carries x_deg/y_deg)
//   output: poll(now_ns, out) fills a fovea_metrics (caller sets h.seq and
//           h.device_id) every 1/update_hz and returns true; fields without
//           enough data stay NaN with their FOVEA_MET_* bit clear.
// Definitions (docs/accuracy.md "Metrics"):
//   concentration  = 1 / (1 + M / M0), M = sum of saccade amplitudes in the
//                    window / window length (deg/s, "gaze travel rate"),
//                    M0 = the user's baseline travel rate (default 10 deg/s):
//                    seed 000's "amplitude of eye movements in certain periods
//                    of time", 1 = still, 0.5 = moving as much as baseline.
//   fixation_rate, fixation_mean, saccade_amplitude: over the window.
//   dwell_ms       = time gaze has stayed within dwell_radius_deg of where
//                    the current dwell began (blinks do not break it).
//   coefficient_k  = Krejtz et al. 2016: mean over the window's fixations of
//                    z(duration_i) - z(amplitude of the next saccade), with
//                    mu/sigma from a per-user baseline (set_k_baseline), else
//                    from the session so far (running Welford statistics).
//   ipa, lhipa     = Duchowski et al. 2018/2020 on the pupil window, resampled
//                    to pupil_rate_hz (block means; blinks and 2 blocks after
//                    them dropped).
// Bounded memory (rings sized at construction), allocation-free per sample.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fovea_protocol.h"
#include "pupil_load.h"

namespace fovea {

struct MetricsParams {
    double window_s = 10;         // events and gaze metrics
    double pupil_window_s = 16;   // IPA/LHIPA window (>= 64 blocks at pupil_rate_hz)
    double pupil_rate_hz = 62.5;  // analysis rate for IPA/LHIPA
    double input_rate_hz = 500;   // nominal sample rate (block size)
    double update_hz = 2;         // how often poll() publishes
    double dwell_radius_deg = 2.0;
    double baseline_travel_dps = 10; // M0 of the concentration factor
};

struct KBaseline {
    double mu_d_ms = 0, sd_d_ms = 0, mu_a_deg = 0, sd_a_deg = 0;
    bool valid() const { return sd_d_ms > 0 && sd_a_deg > 0; }
};

class Metrics {
public:
    explicit Metrics(const MetricsParams& p = {});
    void on_event(const fovea_event& e);
    void on_gaze(int64_t t_ns, double x_deg, double y_deg, bool gaze_valid, double pupil_mm, bool pupil_valid);
    bool poll(int64_t now_ns, fovea_metrics& out);
    void set_k_baseline(const KBaseline& b) { kb_ = b; }
    KBaseline session_k_stats() const; // what the running statistics are now
    void reset();

private:
    struct Ev { int64_t t_end; uint16_t type; float duration_ms, amplitude_deg, k; };
    static constexpr size_t kEvents = 2048;
    void compute(int64_t now, fovea_metrics& out);

    MetricsParams p_;
    std::array<Ev, kEvents> ev_{};
    size_t ev_head_ = 0, ev_len_ = 0;
    KBaseline kb_;
    // Welford over the session: fixation durations and saccade amplitudes.
    double nd_ = 0, md_ = 0, sd2_ = 0, na_ = 0, ma_ = 0, sa2_ = 0;
    float pending_fix_ms_ = NAN; // last fixation, waiting for its saccade (K)
    // Pupil: block means at the analysis rate.
    std::vector<double> pupil_;    // ring of block means (NaN = dropped)
    std::vector<int64_t> pupil_t_;
    size_t pu_head_ = 0, pu_len_ = 0;
    double blk_sum_ = 0;
    int blk_n_ = 0, blk_size_ = 8, blk_bad_ = 0, after_blink_ = 0;
    int64_t blk_t_ = 0;
    std::vector<double> window_;   // contiguous copy for the wavelet
    PupilLoad load_;
    // Dwell.
    double dw_x_ = 0, dw_y_ = 0;
    int64_t dw_start_ = 0, last_gaze_t_ = 0;
    bool dw_active_ = false;
    int64_t last_emit_ = INT64_MIN;
};

} // namespace fovea

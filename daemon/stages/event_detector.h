// Stage: online eye-movement event detection.
//   input : one gaze stream, pushed per sample: push(const fovea_gaze_sample&)
//           (uses the eye chosen by params.eye; time from t_device_ns when
//           set, else t_host_ns), or push(t_ns, x_px, y_px, valid) directly.
//   output: through EventSink, in sample order and delayed by a fixed
//           look-ahead of params.delay_ms:
//             on_sample(LabelledSample): every input sample with its class
//               (fixation, saccade, PSO, pursuit, blink, or None for short
//               signal loss);
//             on_event(fovea_event): ONSET when a class run starts and OFFSET
//               (amplitude, peak velocity, duration, centroid) when it ends.
//           The caller fills h.seq/h.device_id of events before publishing.
// Algorithm (docs/accuracy.md "Event detection"): Savitzky-Golay velocity in
// deg/s; adaptive, data-driven thresholds from a sliding histogram of speeds
// (REMoDNaV/NH style: peak = median + 2·k·MAD, onset = median + k·MAD,
// iterated below the current peak threshold); saccades start where speed
// crosses the onset threshold on the way to a peak and end on arrival, when
// the eye stops moving forward along the saccade (or slows below onset);
// renewed forward motion right after resumes the saccade; PSOs are the
// above-threshold wobble within max_pso_ms after a saccade, never faster than
// the saccade itself (faster motion there continues the saccade); blinks are
// signal-loss runs >= min_blink_ms, widened by the lid-artefact margin;
// pursuit is a slow segment whose smoothed speed (regression slope over the
// slow run, pursuit_back_ms back to pursuit_ahead_ms ahead, covering >=
// min_pursuit_ms) is above a threshold that falls with the window length
// (pursuit_dps, pursuit_exp). Fixation vs pursuit is decided as soon as the
// forward windows are covered; the look-ahead left until emission merges
// shorter pursuit runs between fixations into one fixation.
// Short signal loss (< min_blink_ms) is labelled None. The input's nominal
// rate must be given (rate_hz): velocities need the sample spacing to be
// within 0.25-4x of it, else they count as a gap. Bounded memory (fixed
// ring buffers), allocation-free per sample, deterministic.
#pragma once

#include <array>
#include <cstdint>

#include "fovea_protocol.h"
#include "foundation/geometry.h"

namespace fovea {

enum class EyeClass : uint8_t { None = 0, Fixation = 1, Saccade = 2, Pso = 3, Pursuit = 4, Blink = 5 };

struct LabelledSample {
    int64_t t_ns = 0;
    float x_px = NAN, y_px = NAN; // as given (NaN when invalid)
    double x_deg = NAN, y_deg = NAN;
    double speed_dps = NAN;
    EyeClass label = EyeClass::None;
    uint64_t index = 0; // running sample number since construction/reset
};

class EventSink {
public:
    virtual ~EventSink() = default;
    virtual void on_sample(const LabelledSample&) {}
    virtual void on_event(const fovea_event&) {}
};

struct EventDetectorParams {
    ViewGeometry geometry{};
    enum class Eye { Left, Right, Average } eye = Eye::Average; // Average needs both eyes valid
    double rate_hz = 500;          // nominal rate: sizes the windows below
    double delay_ms = 100;         // look-ahead (decision latency)
    double velocity_window_ms = 4; // Savitzky-Golay derivative window (short: keeps the PSO reversal sharp)
    double noise_window_s = 8;     // speed histogram for the adaptive thresholds
    double peak_start_dps = 300;   // first peak threshold of the iteration
    double noise_factor = 4;       // k in median + k·MAD
    double min_onset_dps = 20;     // floors for very quiet data
    double min_peak_dps = 50;
    double min_saccade_ms = 8;
    double max_saccade_ms = 120;
    double max_pso_ms = 36;
    double pso_factor = 1.0;       // PSO: speed > pso_factor · onset threshold
    double offset_fraction = 0.0;  // saccade ends when its forward speed drops below this fraction of its peak
    double resume_fraction = 0.3;  // forward speed (of peak) that resumes a saccade right after its end
    double pso_quiet_ms = 6;       // PSO ends after this long below the PSO threshold
    // A post-saccadic wobble is slower than the saccade it follows: speed
    // above pso_max_ratio x the saccade's peak speed in the PSO window means
    // the saccade goes on (it stopped early, at a hesitation), not a PSO.
    double pso_max_ratio = 1;
    double min_blink_ms = 10;
    double blink_pre_ms = 40, blink_post_ms = 120; // lid-artefact margins around loss
    // Pursuit: the regression slope over the slow run must exceed what
    // fixational drift and noise give over a window of that length T:
    // pursuit_dps · (pursuit_ref_ms / T)^pursuit_exp, for T >= min_pursuit_ms
    // (a slope's noise falls with T; exp 0 = one threshold for every T).
    double pursuit_dps = 5;
    double pursuit_exp = 1;
    double pursuit_ref_ms = 200;
    double min_pursuit_ms = 60;    // less sustained motion than this is a fixation
    double pursuit_back_ms = 500;  // regression window: this far back ...
    double pursuit_ahead_ms = 80;  // ... and ahead (within the slow run)

    // The defaults above are the setting leave-one-participant-out
    // cross-validation picks on still images (docs/accuracy.md §4); this one
    // is what it picks on moving stimuli (dots, video), where slow pursuit is
    // common: a lower, shorter pursuit test.
    static EventDetectorParams moving_stimuli() {
        EventDetectorParams p;
        p.noise_factor = 4.5;
        p.pso_factor = 1.0;
        p.pursuit_dps = 3;
        p.pursuit_exp = 1;
        p.min_pursuit_ms = 60;
        p.pursuit_back_ms = 300;
        return p;
    }
};

class EventDetector {
public:
    explicit EventDetector(const EventDetectorParams& p = {});
    void push(const fovea_gaze_sample& s, EventSink& sink);
    void push(int64_t t_ns, double x_px, double y_px, bool valid, EventSink& sink);
    // Emits everything still held back (end of a recording).
    void flush(EventSink& sink);
    void reset();
    double onset_threshold_dps() const { return onset_thr_; }
    double peak_threshold_dps() const { return peak_thr_; }
    int delay_samples() const { return delay_; }

private:
    static constexpr int kRing = 1024;     // >= delay + windows (samples)
    static constexpr int kBins = 2048;     // 0.25 deg/s bins, 0..512 deg/s
    static constexpr double kBinDps = 0.25;
    static constexpr int kHist = 16384;    // max samples in the noise window

    struct Slot {
        int64_t t = 0;
        float px = NAN, py = NAN;
        double x = NAN, y = NAN, v = NAN, vx = 0, vy = 0;
        EyeClass label = EyeClass::None;
        EyeClass slow = EyeClass::None; // fixation/pursuit decision of a slow sample
        bool valid = false;
    };
    Slot& at(uint64_t i) { return ring_[i % kRing]; }
    void velocity_at(uint64_t c);
    void update_thresholds();
    void classify(uint64_t c);
    void emit(uint64_t k, EventSink& sink);
    bool slow_is_pursuit(uint64_t k);
    bool near_blink(uint64_t k) const;
    void drop_old_runs(uint64_t k);
    void decide(uint64_t k);
    void merge_short_pursuit(uint64_t k);
    void track_loss(uint64_t i, bool valid);
    void label_range(uint64_t a, uint64_t b, EyeClass c); // [a, b)
    void event_step(const Slot& s, uint64_t k, EventSink& sink);
    void close_event(EventSink& sink);

    EventDetectorParams p_;
    int delay_ = 50, m_ = 3, pso_n_ = 18, max_sac_n_ = 60, min_sac_n_ = 4, min_blink_n_ = 5;
    int pso_quiet_n_ = 3, blink_pre_n_ = 13, blink_post_n_ = 15, pursuit_back_n_ = 20, pursuit_ahead_n_ = 20, min_pursuit_n_ = 20;
    uint64_t n_ = 0;        // samples pushed
    uint64_t emitted_ = 0;  // samples emitted
    uint64_t decided_ = 0;  // samples with a fixation/pursuit decision
    int decide_lag_ = 50, min_pursuit_run_n_ = 0;
    std::array<Slot, kRing> ring_{};
    std::array<float, kRing> pursuit_thr2_{}; // squared slope threshold by window length (samples)

    // Adaptive thresholds.
    std::array<uint32_t, kBins> hist_{};
    std::array<uint16_t, kHist> hist_ring_{};
    int hist_len_ = 0, hist_cap_ = 4000, hist_head_ = 0;
    uint32_t since_update_ = 0;
    double onset_thr_ = 40, peak_thr_ = 100;

    // Saccade / PSO state on the velocity-centre sample.
    enum class State { Idle, Candidate, Pso } state_ = State::Idle;
    uint64_t cand_start_ = 0, sac_end_ = 0, pso_last_ = 0;
    bool cand_peak_ = false;
    uint64_t pursuit_cache_k_ = UINT64_MAX;
    uint64_t slow_start_ = 0; // first sample of the emitted slow run containing the current one
    bool prev_slow_ = false;
    bool pursuit_cache_ = false, pursuit_cache_fresh_ = false;
    double cand_vmax_ = 0, dir_x_ = 0, dir_y_ = 0;
    int pso_quiet_ = 0;

    // Blink-length loss runs seen at the input, oldest first (bounded ring).
    struct LossRun { uint64_t start, end; }; // end = one past the last lost sample
    std::array<LossRun, 32> runs_{};
    uint32_t runs_head_ = 0, runs_len_ = 0;
    uint64_t loss_start_ = 0;
    bool in_loss_ = false, loss_logged_ = false;

    // Event under construction.
    EyeClass ev_class_ = EyeClass::None;
    int64_t ev_on_ = 0, ev_last_t_ = 0;
    double ev_x0_ = 0, ev_y0_ = 0, ev_x1_ = 0, ev_y1_ = 0, ev_peak_ = 0;
    double ev_sum_px_ = 0, ev_sum_py_ = 0;
    uint32_t ev_n_ = 0, ev_n_px_ = 0;
};

} // namespace fovea

// Ground-truth model of an observer's eyes: fixations with drift and tremor,
// saccades on the main sequence, post-saccadic oscillation, blinks, binocular
// vergence and a pupil. The synthetic tracker and every device emulator draw
// from this one model, and it reports the truth (and the event label) of each
// sample so that accuracy benchmarks can compare the daemon's output with it.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "raw_measure.h"
#include "foundation/geometry.h"

namespace fovea::sim {

enum class Label : uint8_t { Fixation = 1, Saccade = 2, Pso = 3, Pursuit = 4, Blink = 5 };

// A scripted target: screen position in normalized units, depth (m from the
// eyes; 0 = on the screen plane) and how long it is shown, onset to onset:
// targets appear on a fixed schedule and the saccade to each is part of its
// dwell, as when a stimulus program shows them.
struct Target {
    double x_norm = 0.5, y_norm = 0.5;
    double depth_m = 0;
    double dwell_ms = 500;
};

struct ObserverParams {
    enum class Mode { Constant, Random, Scripted } mode = Mode::Random;
    uint64_t seed = 1;
    Screen screen;
    double ipd_m = 0.063;
    double vergence_depth_m = 0;   // 0 = screen distance
    Target constant;               // Constant mode
    std::vector<Target> script;    // Scripted mode (loops)
    bool loop = true;
    // Random scanpath statistics.
    double fixation_mean_ms = 280, fixation_min_ms = 100;
    double saccade_min_deg = 1, saccade_max_deg = 15;
    double drift_deg_per_s = 0.1;  // random-walk speed during fixation
    double tremor_deg = 0.005;     // high-frequency tremor amplitude (SD)
    double blink_rate_hz = 0.25, blink_ms = 150;
    bool pso = true;               // post-saccadic oscillation (damped wobble)
    double pupil_mm = 3.5, pupil_var_mm = 0.2;
    // Scene for Random mode: Free scanning (the statistics above) or Reading
    // (short rightward saccades along lines, a return sweep every ~10
    // fixations, shorter fixations): focal vs ambient viewing for metrics.
    enum class Scene { Free, Reading } scene = Scene::Free;
    // Cognitive-load manipulation of the pupil (0 = none, 1 = high): phasic
    // task-evoked dilations (rise 50 ms, decay 300 ms, exponentially
    // distributed size, mean 0.1 mm) whose rate grows from 0.25 Hz to 3 Hz,
    // and a tonic dilation of 0.3 mm*load.
    double pupil_load = 0;
    double pupil_noise_mm = 0.005; // measurement noise of the pupil diameter
    // Smooth pursuit (Random mode): after a saccade, with this probability the
    // eye follows a target moving at pursuit_min..max deg/s in a random
    // direction for the segment's duration instead of fixating (label Pursuit).
    double pursuit_prob = 0;
    double pursuit_min_dps = 5, pursuit_max_dps = 20;
    RawMeasureModel raw;           // pupil-CR vector model (EyeTruth::raw_x/raw_y)
};

// One eye's true state.
struct EyeTruth {
    double x_deg = 0, y_deg = 0; // visual angle from the screen centre, x right, y down
    double x_px = 0, y_px = 0;
    double pupil_mm = 0;
    double raw_x = 0, raw_y = 0; // pupil-CR vector (camera px) from RawMeasureModel
    bool open = true;
};

struct Truth {
    int64_t t_ns = 0;  // model time since start
    EyeTruth eye[2];   // left, right
    Label label = Label::Fixation;
    double depth_m = 0;            // true vergence depth
    double target_x_norm = 0.5, target_y_norm = 0.5; // cyclopean point on screen
};

class Observer {
public:
    explicit Observer(const ObserverParams& p);
    // Advances the model to time t_ns (monotonic, model clock) and returns the
    // truth. Allocation-free; calls must have non-decreasing t_ns.
    const Truth& at(int64_t t_ns);
    const ObserverParams& params() const { return p_; }

    // Main sequence (Baloh et al. via Carpenter): duration of a saccade.
    static double saccade_duration_ms(double amplitude_deg) { return 2.2 * amplitude_deg + 21; }

private:
    void begin_fixation(int64_t t);
    void begin_saccade(int64_t t, double to_x, double to_y, double depth);
    void next_target(int64_t t);
    void fill_eyes(double cx_deg, double cy_deg, double depth_m);
    double gauss() { return normal_(rng_); }
    double uniform() { return uniform_(rng_); }

    ObserverParams p_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_{0.0, 1.0};
    std::uniform_real_distribution<double> uniform_{0.0, 1.0};
    Truth truth_;

    // Current segment.
    enum class Phase { Fixation, Saccade, Blink } phase_ = Phase::Fixation;
    int64_t seg_start_ = 0, seg_end_ = 0;
    int64_t last_t_ = 0;
    double fx_ = 0, fy_ = 0;          // fixation centre, deg
    double drift_x_ = 0, drift_y_ = 0; // accumulated drift
    double from_x_ = 0, from_y_ = 0, to_x_ = 0, to_y_ = 0; // saccade endpoints
    double amp_ = 0;
    double depth_ = 0, from_depth_ = 0, to_depth_ = 0;
    int64_t pso_end_ = 0;
    double pso_dir_x_ = 0, pso_dir_y_ = 0;
    int64_t next_blink_ = 0;
    size_t script_i_ = 0;
    int64_t target_onset_ = 0; // when the current scripted target appeared
    double pupil_phase_ = 0;
    int reading_word_ = 0;
    bool pursuit_ = false;
    double pv_x_ = 0, pv_y_ = 0; // pursuit velocity, deg/s
    double line_start_x_ = 0;
    // Phasic pupil responses: onset times of the recent ones (ring).
    int64_t phasic_[16] = {};
    double phasic_amp_[16] = {};
    int phasic_n_ = 0;
    int64_t next_phasic_ = 0;
    double pupil_at(int64_t t);
    std::mt19937_64 pupil_rng_; // separate stream: pupil options never change the scanpath
};

ObserverParams::Mode parse_mode(const char* s, bool* ok);

} // namespace fovea::sim

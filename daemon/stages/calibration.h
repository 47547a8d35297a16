// Calibration and validation (driven by the daemon's calibrate/validate
// commands; the fit runs once per calibration, only PolyMap::map runs per
// sample).
//
// Calibration: per eye and axis a 2nd-order polynomial
//   X = a0 + a1 u + a2 v + a3 u v + a4 u^2 + a5 v^2
// from the device's raw measure (e.g. pupil-CR vector), normalised to
// u, v in about [-1, 1], to the screen position: by default the target's
// visual angle (deg, converted to px by the geometry), or px directly. Least squares by SVD (one-sided
// Jacobi), whose singular values also give the condition number; a fit whose
// condition number exceeds max_condition is refused. Outlier targets (the
// worst residual above outlier_deg and outlier_factor x the median residual)
// are dropped one at a time and reported, while at least min_targets remain.
//
// Validation (Holmqvist, Nystrom & Mulvey 2012): per target, accuracy is the
// angle between the eye->mean-gaze and eye->target vectors (eye on the
// screen's axis at the viewing distance); precision is RMS of successive
// sample-to-sample angles and the SD (sqrt(sd_x^2 + sd_y^2), deg). Reported
// as mean and max accuracy and mean precision over targets, with EyeLink's
// GOOD / FAIR / POOR grade.
//
// TargetSampler collects one target's samples allocation-free (fixed
// capacity), skipping the first settle_ms after target onset.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "foundation/geometry.h"

namespace fovea {

struct CalTarget {
    double raw_x = 0, raw_y = 0;       // robust (median) raw measure while fixating the target
    double target_x_px = 0, target_y_px = 0;
};

struct CalibrationParams {
    ViewGeometry geometry{};
    // Fit the polynomial to the targets' visual angles (deg, from the
    // geometry) and convert to px afterwards, or to px directly. The raw
    // measure follows the eye's rotation, so angles leave the polynomial less
    // nonlinearity to absorb (tan of the screen) and it interpolates better.
    bool fit_in_degrees = true;
    double max_condition = 1e4;  // of the normalised design matrix
    double outlier_deg = 1.0;    // never drop a target with a residual below this
    double outlier_factor = 3.0; // ... or below this multiple of the median residual
    size_t min_targets = 7;      // keep at least this many (6 unknowns + 1 redundant)
};

// A fitted mapping raw -> screen px for one eye.
struct PolyMap {
    std::array<double, 6> ax{}, ay{};
    double cx = 0, cy = 0, sx = 1, sy = 1; // raw normalisation: u = (raw_x - cx) / sx
    bool valid = false;
    bool degrees = false;  // polynomial gives visual angle; geometry converts to px
    ViewGeometry geometry{};
    // Per sample: allocation-free; non-finite raw gives valid = false.
    bool map(double raw_x, double raw_y, double& x_px, double& y_px) const;
};

struct CalibrationResult {
    bool ok = false;
    std::string error;          // why not ok (too few targets, ill-conditioned, ...)
    PolyMap map;
    double condition = 0;
    double residual_mean_deg = 0, residual_max_deg = 0; // on the kept targets
    std::vector<size_t> dropped; // indices into the input targets
    std::vector<double> residual_deg; // per input target (dropped ones included)
};

CalibrationResult fit_calibration(const std::vector<CalTarget>& targets, const CalibrationParams& p);

struct ValidationTarget {
    double target_x_px = 0, target_y_px = 0;
    std::vector<std::array<double, 2>> samples_px; // gaze samples while fixating
};

struct TargetQuality {
    double accuracy_deg = 0, rms_s2s_deg = 0, sd_deg = 0;
    size_t samples = 0;
};

struct ValidationReport {
    bool ok = false;
    std::string error;
    std::vector<TargetQuality> targets;
    double accuracy_mean_deg = 0, accuracy_max_deg = 0;
    double rms_s2s_mean_deg = 0, sd_mean_deg = 0;
    const char* grade = "POOR"; // EyeLink: GOOD avg < 1.0 and max < 1.5; FAIR < 1.5 / 2.0
};

ValidationReport validate(const std::vector<ValidationTarget>& targets, const ViewGeometry& g);

// Collects samples for one target; push() is allocation-free.
class TargetSampler {
public:
    static constexpr size_t kCapacity = 4096;
    explicit TargetSampler(double settle_ms = 300) : settle_ns_(int64_t(settle_ms * 1e6)) {}
    void begin(double target_x_px, double target_y_px, int64_t onset_ns);
    void push(int64_t t_ns, double a, double b); // a, b: raw measure or gaze px; non-finite skipped
    size_t count() const { return n_; }
    CalTarget calibration_target() const;       // median of (a, b)
    ValidationTarget validation_target() const; // samples as gaze px

private:
    int64_t settle_ns_, onset_ = 0;
    double tx_ = 0, ty_ = 0;
    std::array<double, kCapacity> a_{}, b_{};
    size_t n_ = 0;
};

} // namespace fovea

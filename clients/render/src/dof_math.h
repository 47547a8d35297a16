// Thin-lens circle of confusion and focus adaptation (seed 000 §3.1),
// as pure functions so they can be tested without GL.
#pragma once

namespace fovea::render {

struct Lens {
    double aperture_m = 0.036;   // a: aperture diameter (f/1.4 at 50 mm; exaggerated on purpose)
    double focal_m = 0.05;       // f
    double max_radius_frac = 1.0 / 40.0; // CoC radius clamp as a fraction of image height
};

// Equation 1: CoC = a*|f/(d0-f)|*|1-d0/dp| (diameter on the sensor, metres).
// Guards: d0 is kept >= f*(1+1e-3) (the lens cannot focus closer than f) and
// dp >= 1e-4 m (a point at the lens would have infinite CoC).
double coc_sensor(double a, double f, double d0, double dp);

// CoC diameter in pixels for an image `height_px` tall with vertical field of
// view `fovy_rad`: the sensor sits at the image distance v = f*d0/(d0-f) and
// is 2*v*tan(fovy/2) tall. This equals a*H*|1-d0/dp| / (2*d0*tan(fovy/2)),
// the blur an accumulation-buffer render with lens radius a/2 produces.
double coc_pixels(const Lens& lens, double d0, double dp, double fovy_rad, int height_px);

// Scale s with CoC_px_diameter = s*|1 - d0/dp| (what the shader evaluates).
double coc_pixel_scale(const Lens& lens, double d0, double fovy_rad, int height_px);

// Equation 2: extrapolated near CoC from the original and blurred near CoC.
inline double extrapolate_near_coc(double original, double blurred) {
    return 2.0 * (original > blurred ? original : blurred) - original;
}

// Exponential focus adaptation in diopters (1/m): D <- D + (Dt - D)(1 - e^(-dt/tau)).
// Held while `frozen` (during a saccade), so focus does not wander mid-flight.
class FocusFilter {
public:
    explicit FocusFilter(double tau_s = 0.2, double min_m = 0.1, double max_m = 1e4)
        : tau_s_(tau_s), min_m_(min_m), max_m_(max_m) {}
    // Returns the filtered focus distance in metres.
    double update(double target_m, double dt_s, bool frozen);
    double focus_m() const { return 1.0 / diopters_; }
    bool initialised() const { return init_; }
    void reset() { init_ = false; }

private:
    double tau_s_, min_m_, max_m_;
    double diopters_ = 1.0;
    bool init_ = false;
};

// Robust focus target from linear depths sampled in a ~1 degree disk: the
// median, so a few samples on an edge or from tracker noise cannot move it.
// Returns fallback_m when there are no samples.
double robust_focus_depth(float* depths, int n, double fallback_m);

} // namespace fovea::render

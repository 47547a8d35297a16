// The 1€ filter (Casiez, Roussel & Vogel, CHI 2012), following the reference
// implementation casiez/OneEuroFilter after its 08/2023 fix: the derivative uses
// the previous *filtered* value; a repeated or backward timestamp keeps the old
// rate. Golden vector: ../shared/data/oneeuro/groundTruth.csv.
#pragma once

#include <cmath>

namespace fovea {

struct OneEuroParams {
    double mincutoff_hz = 1.0; // lower = less jitter at rest
    double beta = 0.0;         // per signal unit; higher = less lag when moving
    double dcutoff_hz = 1.0;   // cutoff of the derivative smoother
    double rate_hz = 120.0;    // assumed rate until timestamps arrive
};

class OneEuro {
public:
    OneEuro() = default;
    explicit OneEuro(const OneEuroParams& p) : p_(p), freq_(p.rate_hz) {}

    // Filters x observed at time t_s (seconds). Non-finite x or t resets the
    // filter and returns x unchanged, so one bad sample cannot poison the state.
    double operator()(double x, double t_s);
    void reset() { primed_ = false; freq_ = p_.rate_hz; }
    bool primed() const { return primed_; }
    const OneEuroParams& params() const { return p_; }

private:
    static double alpha(double cutoff_hz, double freq_hz);

    OneEuroParams p_;
    double freq_ = 120.0;
    double x_prev_ = 0, dx_prev_ = 0, t_prev_ = 0;
    bool primed_ = false;
};

} // namespace fovea

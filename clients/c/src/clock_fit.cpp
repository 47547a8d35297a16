#include "clock_fit.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace fovea::client {

namespace {
constexpr double kRateMax = FOVEA_CLOCK_DRIFT_MAX_PPM * 1e-6;
constexpr int64_t kMinDriftSpanNs = 100'000'000;
} // namespace

bool exchange_point(const Exchange& e, ClockPoint* out) {
    const int64_t proc = e.t2 - e.t1, rtt = (e.t3 - e.t0) - proc;
    if (proc < 0 || rtt < 0) return false;
    out->offset_ns = ((e.t1 - e.t0) + (e.t2 - e.t3)) / 2; // each difference is small: no overflow
    out->ref_daemon_ns = e.t1 + proc / 2;
    out->rtt_ns = rtt;
    // The error is (up - down) / 2 in daemon time; the client's clock measures
    // the round trip at its own rate, which may be kRateMax slow (+1 ns rounding).
    out->bound_ns = int64_t(std::ceil(0.5 * double(rtt) * (1 + kRateMax) + 0.5 * kRateMax * double(proc))) + 1;
    return true;
}

void fit_estimate(const std::deque<ClockPoint>& runs, uint32_t answered, fovea_clock_estimate* out) {
    const size_t size = out->size;
    std::memset(out, 0, sizeof *out);
    out->size = size;
    if (runs.empty()) return;
    const ClockPoint& last = runs.back();
    out->offset_ns = last.offset_ns;
    out->uncertainty_ns = last.bound_ns;
    out->rtt_ns = last.rtt_ns;
    out->ref_daemon_ns = last.ref_daemon_ns;
    out->runs = uint32_t(runs.size());
    out->answered = answered;
    if (runs.size() < 2 || last.ref_daemon_ns - runs.front().ref_daemon_ns < kMinDriftSpanNs) return;
    // Times and offsets relative to the newest run keep the sums small.
    double sw = 0, st = 0, so = 0;
    for (const ClockPoint& p : runs) {
        const double w = 1.0 / (double(p.bound_ns) * double(p.bound_ns));
        sw += w;
        st += w * double(p.ref_daemon_ns - last.ref_daemon_ns);
        so += w * double(p.offset_ns - last.offset_ns);
    }
    const double tm = st / sw, om = so / sw;
    double stt = 0, sto = 0, worst = 0;
    for (const ClockPoint& p : runs) {
        const double w = 1.0 / (double(p.bound_ns) * double(p.bound_ns));
        const double dt = double(p.ref_daemon_ns - last.ref_daemon_ns) - tm;
        stt += w * dt * dt;
        sto += w * dt * (double(p.offset_ns - last.offset_ns) - om);
        worst += w * std::fabs(dt) * double(p.bound_ns);
    }
    if (stt <= 0) return;
    out->drift_ppm = sto / stt * 1e6;
    out->drift_bound_ppm = worst / stt * 1e6;
    out->drift_valid = 1;
}

} // namespace fovea::client

extern "C" {

int64_t fovea_clock_to_local(const fovea_clock_estimate* e, int64_t t_daemon_ns) {
    if (!e) return t_daemon_ns;
    const int64_t dt = t_daemon_ns - e->ref_daemon_ns;
    return t_daemon_ns - e->offset_ns - int64_t(std::llround(e->drift_ppm * 1e-6 * double(dt)));
}

int64_t fovea_clock_to_daemon(const fovea_clock_estimate* e, int64_t t_local_ns) {
    if (!e) return t_local_ns;
    // t_local = t_d - offset - b (t_d - ref)  =>  t_d - ref = (t_local - ref + offset) / (1 - b)
    const double b = e->drift_ppm * 1e-6;
    const int64_t x = t_local_ns - e->ref_daemon_ns + e->offset_ns;
    return e->ref_daemon_ns + int64_t(std::llround(double(x) / (1.0 - b)));
}

int64_t fovea_clock_bound(const fovea_clock_estimate* e, int64_t t_daemon_ns) {
    if (!e) return INT64_MAX;
    const double dt = std::fabs(double(t_daemon_ns - e->ref_daemon_ns));
    const double rate = e->drift_valid ? e->drift_bound_ppm * 1e-6 : FOVEA_CLOCK_DRIFT_MAX_PPM * 1e-6;
    return e->uncertainty_ns + int64_t(std::ceil(rate * dt)) + 1; // +1: the mapping's rounding
}

} // extern "C"

// fovea-bench-filter: fixation jitter against saccade lag for each online
// filter over a parameter sweep, on the observer model with known truth.
//   jitter: RMS of (filtered - true) gaze during fixations, excluding the
//           150 ms after each saccade (deg, both axes pooled).
//   lag90 : median over saccades of the delay of the filtered signal in
//           reaching 90 % of the saccade amplitude, relative to the truth (ms).
// Options: --seconds S (120) --rate HZ (500) --noise DEG (0.2, white, per axis)
//          --seed N (1) --json (output is always JSON).
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bench_common.h"
#include "filters.h"
#include "gaze_filter.h"
#include "observer.h"
#include "one_euro.h"

namespace {

using nlohmann::json;

struct Signal {
    std::vector<double> t, x, y, tx, ty; // time, noisy, truth (deg)
    std::vector<uint8_t> fix_ok;         // 1 where jitter is scored
    struct Sac { size_t on, off; double x0, y0, ux, uy, amp; };
    std::vector<Sac> sacs;
};

Signal make_signal(double seconds, double rate, double noise, uint64_t seed) {
    fovea::sim::ObserverParams p;
    p.seed = seed;
    p.blink_rate_hz = 0; // blinks are the event detector's business, not the filter's
    fovea::sim::Observer obs(p);
    std::mt19937_64 rng(seed ^ 0xf11e7ull);
    std::normal_distribution<double> n(0, noise);
    Signal s;
    const size_t N = size_t(seconds * rate);
    std::vector<uint8_t> lab(N);
    for (size_t i = 0; i < N; ++i) {
        const auto& tr = obs.at(int64_t(double(i) / rate * 1e9));
        s.t.push_back(double(i) / rate);
        s.tx.push_back(tr.eye[0].x_deg);
        s.ty.push_back(tr.eye[0].y_deg);
        s.x.push_back(tr.eye[0].x_deg + n(rng));
        s.y.push_back(tr.eye[0].y_deg + n(rng));
        lab[i] = uint8_t(tr.label);
    }
    s.fix_ok.assign(N, 0);
    size_t last_sac_end = 0;
    bool seen = false;
    for (size_t i = 0; i < N; ++i) {
        if (lab[i] == uint8_t(fovea::sim::Label::Saccade)) {
            size_t j = i;
            while (j < N && lab[j] == lab[i]) ++j;
            const double dx = s.tx[j - 1] - s.tx[i], dy = s.ty[j - 1] - s.ty[i];
            const double a = std::hypot(dx, dy);
            if (i > 0 && j < N && a > 0.5) s.sacs.push_back({i, j, s.tx[i], s.ty[i], dx / a, dy / a, a});
            last_sac_end = j;
            seen = true;
            i = j - 1;
            continue;
        }
        if (seen && lab[i] == uint8_t(fovea::sim::Label::Fixation) && s.t[i] - s.t[last_sac_end] > 0.150)
            s.fix_ok[i] = 1;
    }
    return s;
}

struct Score { double jitter, lag90, ns; };

template <class MakeFilter>
Score score(const Signal& s, MakeFilter make) {
    auto fx = make();
    auto fy = make();
    const size_t N = s.t.size();
    std::vector<double> ox(N), oy(N);
    const double t0 = fovea::bench::cpu_ns();
    for (size_t i = 0; i < N; ++i) {
        ox[i] = fx(s.x[i], s.t[i]);
        oy[i] = fy(s.y[i], s.t[i]);
    }
    const double ns = (fovea::bench::cpu_ns() - t0) / double(2 * N);
    double se = 0;
    size_t n = 0;
    for (size_t i = 0; i < N; ++i)
        if (s.fix_ok[i]) {
            se += (ox[i] - s.tx[i]) * (ox[i] - s.tx[i]) + (oy[i] - s.ty[i]) * (oy[i] - s.ty[i]);
            n += 2;
        }
    std::vector<double> lags;
    for (const auto& c : s.sacs) {
        auto cross = [&](const std::vector<double>& X, const std::vector<double>& Y) -> double {
            // Linear interpolation between samples: sub-sample lag resolution.
            double prev = 0;
            for (size_t i = c.on; i < std::min(N, c.off + 200); ++i) {
                const double d = (X[i] - c.x0) * c.ux + (Y[i] - c.y0) * c.uy;
                if (d >= 0.9 * c.amp) {
                    if (i == c.on || d == prev) return s.t[i];
                    const double f = (0.9 * c.amp - prev) / (d - prev);
                    return s.t[i - 1] + f * (s.t[i] - s.t[i - 1]);
                }
                prev = d;
            }
            return NAN;
        };
        const double tt = cross(s.tx, s.ty), tf = cross(ox, oy);
        lags.push_back(std::isfinite(tf) ? (tf - tt) * 1e3 : 400.0); // never reached: count as 400 ms
    }
    return {std::sqrt(se / double(n)), fovea::bench::median(lags), ns};
}

json point(const json& params, const Score& sc) {
    return {{"params", params}, {"jitter_deg", sc.jitter}, {"lag90_ms", sc.lag90}, {"ns_per_sample", sc.ns}};
}

} // namespace

int main(int argc, char** argv) {
    fovea::bench::Args a(argc, argv, {"json", "seconds", "rate", "noise", "seed"});
    const double seconds = a.num("seconds", 120), rate = a.num("rate", 500), noise = a.num("noise", 0.2);
    if (!(seconds > 1 && seconds < 1e5) || !(rate > 10 && rate < 1e5) || !(noise >= 0 && noise < 10))
        fovea::bench::Args::fail("--seconds, --rate or --noise out of range");
    const Signal s = make_signal(seconds, rate, noise, uint64_t(a.num("seed", 1)));

    json out = fovea::bench::run_info("filter");
    out["signal"] = {{"seconds", seconds}, {"rate_hz", rate}, {"noise_deg", noise},
                     {"saccades", s.sacs.size()}, {"model", "sim::Observer random scanpath, 1-15 deg saccades"}};
    out["raw"] = point(json::object(), score(s, [] { return [](double x, double) { return x; }; }));

    json& f = out["filters"];
    for (double mc : {0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0})
        for (double beta : {0.0, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0}) {
            fovea::OneEuroParams p{mc, beta, 1.0, rate};
            f["one_euro"].push_back(point({{"mincutoff_hz", mc}, {"beta", beta}, {"dcutoff_hz", 1.0}},
                                          score(s, [&] { return fovea::OneEuro(p); })));
        }
    for (int n : {2, 3, 4, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64})
        f["moving_average"].push_back(point({{"n", n}}, score(s, [&] { return fovea::MovingAverage(size_t(n)); })));
    for (double q : {1.0, 10.0, 100.0, 1e3, 1e4, 3e4, 1e5, 3e5, 1e6, 1e7}) {
        fovea::KalmanParams p{q, noise * noise > 0 ? noise * noise : 1e-4, rate, 0.1};
        f["kalman"].push_back(point({{"q", q}, {"r", p.r}}, score(s, [&] { return fovea::KalmanCV<double>(p); })));
    }
    for (int st : {1, 2})
        f["stampe"].push_back(point({{"stages", st}}, score(s, [&] { return fovea::StampeFilter(st); })));

    // Per filter: the least-lag setting whose jitter is at most 35 % of the raw
    // noise (the criterion of the reference table in algorithms.md §1.1).
    const double budget = 0.35 * out["raw"]["jitter_deg"].get<double>();
    for (auto& [name, pts] : f.items()) {
        json best;
        for (auto& pt : pts)
            if (pt["jitter_deg"].get<double>() <= budget &&
                (best.is_null() || pt["lag90_ms"].get<double>() < best["lag90_ms"].get<double>()))
                best = pt;
        out["least_lag_at_35pct_jitter"][name] = best;
    }
    const fovea::GazeFilterParams def;
    out["default"] = {{"filter", "one_euro"}, {"mincutoff_hz", def.one_euro.mincutoff_hz},
                      {"beta", def.one_euro.beta}, {"dcutoff_hz", def.one_euro.dcutoff_hz}};
    out["default"]["score"] = point(json::object(), score(s, [&] { return fovea::OneEuro(def.one_euro); }));
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
}

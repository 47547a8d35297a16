// fovea-bench-predict: gaze predicted at display time (GazePredictor +
// libfovea's fovea_predict_gaze, exactly what a client evaluates) against
// the no-prediction baseline (the newest sample), in the same run:
//  - error vs horizon (5..30 ms) on the Andersson recordings (truth = the
//    recorded sample at t0 + h, so both methods carry its noise) and on the
//    synthetic observer (truth = the model's noise-free eye), overall and by
//    the phase at t0 (human label / model label);
//  - saccade landing error vs the fraction of the saccade elapsed (human- or
//    model-labelled saccades >= 1 deg; truth = position at the saccade's last
//    sample);
//  - the predictor's parameters chosen by leave-one-participant-out CV on
//    the Andersson recordings (objective: mean error at 10 ms), CV error
//    beside in-sample;
//  - ns per sample (push, thread CPU time).
// Options: --data DIR (Andersson layout; that part is skipped when absent)
//          --seconds S (observer, 120) --noise DEG (observer, 0.05) --json
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "andersson_data.h"
#include "bench_common.h"
#include "event_cv.h"
#include "fovea/fovea.h"
#include "gaze_predictor.h"
#include "observer.h"

namespace {

using nlohmann::json;

struct Trace {
    std::string name, stimulus;
    fovea::ViewGeometry geo;
    double fs = 500;
    std::vector<int64_t> t;
    std::vector<double> x, y;   // input, px (NaN = invalid)
    std::vector<double> tx, ty; // truth, deg (NaN = none)
    std::vector<uint8_t> label; // 1 fixation 2 saccade 3 PSO 4 pursuit 5 blink
};

Trace from_recording(const fovea::bench::Recording& r) {
    Trace tr;
    tr.name = r.name;
    tr.stimulus = r.stimulus;
    tr.geo = r.geo;
    tr.fs = r.fs;
    for (size_t i = 0; i < r.t.size(); ++i) {
        tr.t.push_back(int64_t(std::llround(r.t[i] * 1e9)));
        tr.x.push_back(r.x[i]);
        tr.y.push_back(r.y[i]);
        tr.tx.push_back(r.geo.x_deg(r.x[i]));
        tr.ty.push_back(r.geo.y_deg(r.y[i]));
        tr.label.push_back(r.mn[i]);
    }
    return tr;
}

Trace from_observer(double seconds, double noise_deg, uint64_t seed) {
    fovea::sim::ObserverParams p;
    p.seed = seed;
    p.pursuit_prob = 0.3; // a third of the slow phases are 5-20 deg/s pursuit
    fovea::sim::Observer obs(p);
    Trace tr;
    tr.name = "observer";
    tr.stimulus = "model";
    tr.geo = {p.screen.width_px, p.screen.height_px, p.screen.width_m, p.screen.height_m, p.screen.distance_m};
    std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
    std::normal_distribution<double> n(0, noise_deg / p.screen.deg_per_px());
    const size_t N = size_t(seconds * tr.fs);
    for (size_t i = 0; i < N; ++i) {
        const int64_t t = int64_t(i) * 2'000'000;
        const auto& s = obs.at(t);
        tr.t.push_back(t);
        const bool open = s.eye[0].open;
        tr.x.push_back(open ? s.eye[0].x_px + n(rng) : NAN);
        tr.y.push_back(open ? s.eye[0].y_px + n(rng) : NAN);
        tr.tx.push_back(open ? tr.geo.x_deg(s.eye[0].x_px) : NAN);
        tr.ty.push_back(open ? tr.geo.y_deg(s.eye[0].y_px) : NAN);
        tr.label.push_back(uint8_t(s.label));
    }
    return tr;
}

constexpr int kHorizons[] = {5, 10, 15, 20, 25, 30};
constexpr int kH = 6;
constexpr double kFractions[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
constexpr int kF = 10;

// Errors of one trace: per horizon (all, and by phase at t0) and per
// landing fraction, for prediction and baseline.
struct Errors {
    std::vector<double> pred[kH][6], base[kH][6]; // [horizon][phase 0=all,1..4]
    std::vector<double> land_pred[kF], land_base[kF];
    std::vector<double> detected[kF];
    void merge(const Errors& o) {
        for (int h = 0; h < kH; ++h)
            for (int c = 0; c < 6; ++c) {
                pred[h][c].insert(pred[h][c].end(), o.pred[h][c].begin(), o.pred[h][c].end());
                base[h][c].insert(base[h][c].end(), o.base[h][c].begin(), o.base[h][c].end());
            }
        for (int f = 0; f < kF; ++f) {
            land_pred[f].insert(land_pred[f].end(), o.land_pred[f].begin(), o.land_pred[f].end());
            land_base[f].insert(land_base[f].end(), o.land_base[f].begin(), o.land_base[f].end());
            detected[f].insert(detected[f].end(), o.detected[f].begin(), o.detected[f].end());
        }
    }
};

double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / double(v.size());
}

Errors evaluate(const Trace& tr, const fovea::GazePredictorParams& base, double* ns_per_sample) {
    fovea::GazePredictorParams p = base;
    p.geometry = tr.geo;
    p.rate_hz = tr.fs;
    fovea::GazePredictor pred(p);
    const size_t N = tr.t.size();
    std::vector<fovea_gaze_prediction> recs(N);
    const double c0 = fovea::bench::cpu_ns();
    for (size_t i = 0; i < N; ++i)
        recs[i] = pred.push(tr.t[i], tr.x[i], tr.y[i], std::isfinite(tr.x[i]) && std::isfinite(tr.y[i]), i);
    if (ns_per_sample) *ns_per_sample = (fovea::bench::cpu_ns() - c0) / double(N);
    Errors e;
    auto err = [&](double xpx, double ypx, size_t j) {
        return std::hypot(tr.geo.x_deg(xpx) - tr.tx[j], tr.geo.y_deg(ypx) - tr.ty[j]);
    };
    for (int h = 0; h < kH; ++h) {
        const size_t step = size_t(std::lround(kHorizons[h] * 1e-3 * tr.fs));
        for (size_t i = 0; i + step < N; ++i) {
            const size_t j = i + step;
            if (!std::isfinite(tr.x[i]) || !std::isfinite(tr.tx[j])) continue;
            fovea_gaze_estimate g;
            if (fovea_predict_gaze(&recs[i], tr.t[j], &g) != FOVEA_OK) continue; // same pairs for both
            const double ep = err(g.x_px, g.y_px, j), eb = err(tr.x[i], tr.y[i], j);
            const int c = tr.label[i] >= 1 && tr.label[i] <= 4 ? tr.label[i] : 5;
            e.pred[h][0].push_back(ep);
            e.base[h][0].push_back(eb);
            e.pred[h][c].push_back(ep);
            e.base[h][c].push_back(eb);
        }
    }
    // Labelled saccades >= 1 deg with valid samples throughout.
    for (size_t a = 0; a < N;) {
        if (tr.label[a] != 2) { ++a; continue; }
        size_t b = a;
        bool ok = true;
        while (b < N && tr.label[b] == 2) ok = ok && std::isfinite(tr.x[b]) && std::isfinite(tr.tx[b]), ++b;
        const size_t last = b - 1;
        if (ok && b - a >= 3 && a > 0) {
            const double lx = tr.tx[last], ly = tr.ty[last];
            const double amp = std::hypot(lx - tr.tx[a], ly - tr.ty[a]);
            if (amp >= 1) {
                for (int f = 0; f < kF; ++f) {
                    const size_t k = a + size_t(std::lround(kFractions[f] * double(last - a)));
                    const fovea_gaze_prediction& r = recs[k];
                    const bool land = (r.valid & FOVEA_PRED_LANDING) && r.phase == FOVEA_PRED_SACCADE;
                    const double px = land ? r.landing_x_px : tr.x[k], py = land ? r.landing_y_px : tr.y[k];
                    e.land_pred[f].push_back(std::hypot(tr.geo.x_deg(px) - lx, tr.geo.y_deg(py) - ly));
                    e.land_base[f].push_back(std::hypot(tr.geo.x_deg(tr.x[k]) - lx, tr.geo.y_deg(tr.y[k]) - ly));
                    e.detected[f].push_back(land ? 1 : 0);
                }
            }
        }
        a = b;
    }
    return e;
}

double r3(double v) { return std::isfinite(v) ? std::round(v * 1000) / 1000 : v; }

json report(const Errors& e) {
    const char* phase[] = {"all", "fixation", "saccade", "pso", "pursuit", "other"};
    json out;
    for (int h = 0; h < kH; ++h) {
        json& o = out["horizon"][std::to_string(kHorizons[h]) + "ms"];
        for (int c = 0; c < 6; ++c) {
            if (e.pred[h][c].empty()) continue;
            o[phase[c]] = {{"pred_mean", r3(mean(e.pred[h][c]))}, {"pred_median", r3(fovea::bench::median(e.pred[h][c]))},
                           {"pred_p95", r3(fovea::bench::percentile(e.pred[h][c], 95))},
                           {"none_mean", r3(mean(e.base[h][c]))}, {"none_median", r3(fovea::bench::median(e.base[h][c]))},
                           {"none_p95", r3(fovea::bench::percentile(e.base[h][c], 95))}, {"n", e.pred[h][c].size()}};
        }
    }
    for (int f = 0; f < kF; ++f) {
        char k[16];
        std::snprintf(k, sizeof k, "%.1f", kFractions[f]);
        out["landing"][k] = {{"pred_mean", r3(mean(e.land_pred[f]))}, {"pred_median", r3(fovea::bench::median(e.land_pred[f]))},
                             {"none_mean", r3(mean(e.land_base[f]))}, {"none_median", r3(fovea::bench::median(e.land_base[f]))},
                             {"detected", r3(mean(e.detected[f]))}, {"n", e.land_pred[f].size()}};
    }
    return out;
}

struct Point {
    std::string desc;
    fovea::GazePredictorParams p;
};

std::vector<Point> make_grid(const fovea::GazePredictorParams& base) {
    std::vector<Point> out;
    for (double k : {4.0, 6.0})
        for (double pd : {4.0, 8.0, 12.0})
            for (double pw : {60.0, 120.0})
                for (double ex : {1.0}) { // minimum jerk: 0.65 won the 10 ms objective by 0.001 deg and put landings behind the eye
                    Point g{"", base};
                    g.p.onset_noise_factor = k;
                    g.p.pursuit_dps = pd;
                    g.p.pursuit_window_ms = pw;
                    g.p.profile_exp = ex;
                    char b[128];
                    std::snprintf(b, sizeof b, "onset_noise_factor=%g,pursuit_dps=%g,pursuit_window_ms=%g,profile_exp=%g", k, pd, pw, ex);
                    g.desc = b;
                    out.push_back(g);
                }
    return out;
}

} // namespace

int main(int argc, char** argv) {
    fovea::bench::Args a(argc, argv, {"data", "seconds", "noise", "json"});
    const std::string dir = a.str("data", "");
    const double seconds = a.num("seconds", 120), noise = a.num("noise", 0.05);
    if (!(seconds > 1 && seconds < 3600)) fovea::bench::Args::fail("--seconds: 1..3600");
    if (!(noise >= 0 && noise < 5)) fovea::bench::Args::fail("--noise: 0..5 deg");
    const fovea::GazePredictorParams defaults;
    json out;
    std::vector<double> ns;
    {
        const Trace tr = from_observer(seconds, noise, 7);
        double n1 = 0;
        Errors e = evaluate(tr, defaults, &n1);
        ns.push_back(n1);
        out["observer"] = report(e);
        out["observer"]["noise_deg"] = noise;
        out["observer"]["seconds"] = seconds;
    }
    if (!dir.empty()) {
        std::vector<fovea::bench::Recording> recs;
        try {
            recs = fovea::bench::load_dir(dir);
        } catch (const std::exception& ex) {
            fovea::bench::Args::fail(ex.what());
        }
        std::vector<Trace> traces;
        for (auto& r : recs) traces.push_back(from_recording(r));
        Errors all;
        for (auto& tr : traces) {
            double n1 = 0;
            all.merge(evaluate(tr, defaults, &n1));
            ns.push_back(n1);
        }
        out["andersson"] = report(all);
        // CV: each participant's recordings evaluated with the grid point
        // that minimises the mean 10 ms error on everyone else's.
        const auto grid = make_grid(defaults);
        std::vector<std::vector<Errors>> ge(grid.size());
        for (size_t g = 0; g < grid.size(); ++g)
            for (auto& tr : traces) ge[g].push_back(evaluate(tr, grid[g].p, nullptr));
        auto score = [&](size_t g, const std::string& skip) {
            double s = 0, n = 0;
            for (size_t r = 0; r < traces.size(); ++r)
                if (fovea::bench::participant_of(traces[r].name) != skip)
                    for (double v : ge[g][r].pred[1][0]) { s += v; n += 1; }
            return n ? s / n : 1e9;
        };
        std::vector<std::string> parts;
        for (auto& tr : traces) {
            const auto pp = fovea::bench::participant_of(tr.name);
            if (std::find(parts.begin(), parts.end(), pp) == parts.end()) parts.push_back(pp);
        }
        Errors cv;
        json chosen;
        for (auto& pp : parts) {
            size_t best = 0;
            for (size_t g = 1; g < grid.size(); ++g)
                if (score(g, pp) < score(best, pp)) best = g;
            chosen[pp] = grid[best].desc;
            for (size_t r = 0; r < traces.size(); ++r)
                if (fovea::bench::participant_of(traces[r].name) == pp) cv.merge(ge[best][r]);
        }
        size_t all_best = 0;
        for (size_t g = 1; g < grid.size(); ++g)
            if (score(g, "") < score(all_best, "")) all_best = g;
        out["andersson_cv"] = report(cv);
        out["andersson_cv"]["scheme"] = "leave-one-participant-out, objective: mean error at 10 ms";
        out["andersson_cv"]["chosen"] = chosen;
        out["andersson_cv"]["all_data_choice"] = grid[all_best].desc;
    }
    out["ns_per_sample"] = std::round(fovea::bench::median(ns) * 10) / 10;
    out["info"] = fovea::bench::run_info("predict");
    out["info"]["note"] = "errors in deg; pred = GazePredictor record evaluated by fovea_predict_gaze at t0 + h; "
                          "none = the newest sample at t0; same sample pairs for both";
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
}

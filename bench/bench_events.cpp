// fovea-bench-events: sample-level Cohen's kappa of the online event detector
// (and of I-VT / I-DT baselines) on hand-labelled recordings in the layout of
// ../shared/data/andersson2017, one class against the rest, pooled over all
// recordings of a stimulus type, against both coders' labels concatenated
// (Andersson et al. 2017), plus ns per sample of the detector.
// Also: parameters chosen by leave-one-participant-out cross-validation over
// a grid (CV kappa beside in-sample kappa), event-level F1 and onset/offset
// error (Hooge et al. 2018), human MN-vs-RA agreement, and REMoDNaV's labels
// (bench/remodnav_labels.py in the venv's Python; skipped with a message when
// remodnav is not installed) scored the same way.
// Options: --data DIR (required) --json  --set name=value (detector
// parameter override, repeatable via comma: --set noise_factor=4,pso_factor=.5)
// --no-cv (skip the grid) --python PATH (default: the venv beside bin/)
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "andersson_data.h"
#include "event_cv.h"
#include "event_scoring.h"
#include "subprocess.h"
#include "baselines.h"
#include "bench_common.h"
#include "event_detector.h"

namespace {

using fovea::EyeClass;
using nlohmann::json;

struct Collect : fovea::EventSink {
    std::vector<uint8_t>* labels;
    size_t events = 0;
    void on_sample(const fovea::LabelledSample& s) override { (*labels)[s.index] = uint8_t(s.label); }
    void on_event(const fovea_event&) override { ++events; }
};

std::map<std::string, double*> param_table(fovea::EventDetectorParams& p) {
    return {{"delay_ms", &p.delay_ms}, {"velocity_window_ms", &p.velocity_window_ms},
            {"noise_window_s", &p.noise_window_s}, {"peak_start_dps", &p.peak_start_dps},
            {"noise_factor", &p.noise_factor}, {"min_onset_dps", &p.min_onset_dps},
            {"min_peak_dps", &p.min_peak_dps}, {"min_saccade_ms", &p.min_saccade_ms},
            {"max_saccade_ms", &p.max_saccade_ms}, {"max_pso_ms", &p.max_pso_ms},
            {"pso_factor", &p.pso_factor}, {"offset_fraction", &p.offset_fraction}, {"pso_quiet_ms", &p.pso_quiet_ms}, {"pso_max_ratio", &p.pso_max_ratio}, {"resume_fraction", &p.resume_fraction}, {"min_blink_ms", &p.min_blink_ms},
            {"blink_pre_ms", &p.blink_pre_ms}, {"blink_post_ms", &p.blink_post_ms},
            {"pursuit_dps", &p.pursuit_dps}, {"pursuit_ref_ms", &p.pursuit_ref_ms}, {"pursuit_exp", &p.pursuit_exp}, {"pursuit_back_ms", &p.pursuit_back_ms}, {"pursuit_ahead_ms", &p.pursuit_ahead_ms},
            {"min_pursuit_ms", &p.min_pursuit_ms}};
}

std::vector<uint8_t> detect(const fovea::bench::Recording& r, const fovea::EventDetectorParams& base, size_t* events) {
    fovea::EventDetectorParams p = base;
    p.geometry = r.geo;
    p.rate_hz = r.fs;
    fovea::EventDetector d(p);
    std::vector<uint8_t> labels(r.t.size(), 0);
    Collect sink;
    sink.labels = &labels;
    for (size_t i = 0; i < r.t.size(); ++i) {
        const bool ok = std::isfinite(r.x[i]) && std::isfinite(r.y[i]);
        d.push(int64_t(std::llround(r.t[i] * 1e9)), r.x[i], r.y[i], ok, sink);
    }
    d.flush(sink);
    if (events) *events += sink.events;
    return labels;
}


using fovea::bench::kClassName;

// kappa[stimulus][class] for one labelling of every recording (recordings
// with an empty labelling are left out).
json kappas(const std::vector<fovea::bench::Recording>& recs, const std::vector<std::vector<uint8_t>>& labels) {
    json out;
    for (const char* stim : {"img", "dots", "video"}) {
        fovea::bench::KappaCounts k[6];
        bool any = false;
        for (size_t i = 0; i < recs.size(); ++i) {
            if (recs[i].stimulus != stim || labels[i].empty()) continue;
            any = true;
            const auto c = fovea::bench::count_kappa(labels[i], recs[i]);
            for (int cl = 1; cl <= 5; ++cl) {
                k[cl].n += c.k[cl].n; k[cl].a += c.k[cl].a; k[cl].b += c.k[cl].b; k[cl].ab += c.k[cl].ab;
            }
        }
        if (!any) continue;
        for (int c = 1; c <= 5; ++c) out[stim][kClassName[c]] = std::round(k[c].kappa() * 1000) / 1000;
    }
    return out;
}

double r1(double v) { return std::isfinite(v) ? std::round(v * 10) / 10 : v; }

// Event-level scores, both coders pooled (or one coder's labels as "detected"
// against the other's when human_a is set).
json event_scores(const std::vector<fovea::bench::Recording>& recs, const std::vector<std::vector<uint8_t>>* labels,
                  bool human) {
    json out;
    for (const char* stim : {"img", "dots", "video"}) {
        fovea::bench::EventCounts e[6];
        bool any = false;
        for (size_t i = 0; i < recs.size(); ++i) {
            if (recs[i].stimulus != stim) continue;
            if (!human && (*labels)[i].empty()) continue;
            any = true;
            for (int c = 1; c <= 4; ++c) {
                if (human) {
                    e[c].merge(fovea::bench::match_events(recs[i].mn, recs[i].ra, c, recs[i].fs));
                } else {
                    e[c].merge(fovea::bench::match_events((*labels)[i], recs[i].mn, c, recs[i].fs));
                    e[c].merge(fovea::bench::match_events((*labels)[i], recs[i].ra, c, recs[i].fs));
                }
            }
        }
        if (!any) continue;
        for (int c = 1; c <= 4; ++c) {
            json& o = out[stim][kClassName[c]];
            o["f1"] = std::isfinite(e[c].f1()) ? json(std::round(e[c].f1() * 1000) / 1000) : json(nullptr);
            o["onset_ms_median_abs"] = r1(fovea::bench::median_abs(e[c].onset_ms));
            o["offset_ms_median_abs"] = r1(fovea::bench::median_abs(e[c].offset_ms));
            o["onset_ms_mean"] = r1(fovea::bench::mean_of(e[c].onset_ms));
            o["offset_ms_mean"] = r1(fovea::bench::mean_of(e[c].offset_ms));
            o["matched"] = e[c].tp;
        }
    }
    return out;
}

// The CV grid: saccade/PSO thresholds and the pursuit rule. The defaults of
// EventDetectorParams are the point this procedure picks on all recordings.
struct GridPoint {
    std::string desc;
    fovea::EventDetectorParams p;
};

std::vector<GridPoint> make_grid(const fovea::EventDetectorParams& base) {
    const std::vector<std::pair<std::string, std::vector<double>>> axes = {
        {"noise_factor", {3.5, 4, 4.5, 5}},
        {"pso_factor", {0.8, 0.9, 1.0, 1.1}},
        {"pursuit_dps", {2, 3, 4, 5, 6}},
        {"pursuit_exp", {0, 1}},
        {"min_pursuit_ms", {60, 150}},
        {"pursuit_back_ms", {300, 500}},
    };
    std::vector<GridPoint> out{{"", base}};
    for (auto& [name, vals] : axes) {
        std::vector<GridPoint> next;
        for (auto& g : out)
            for (double v : vals) {
                GridPoint h = g;
                *param_table(h.p)[name] = v;
                char buf[64];
                std::snprintf(buf, sizeof buf, "%s%s=%g", h.desc.empty() ? "" : ",", name.c_str(), v);
                h.desc += buf;
                next.push_back(h);
            }
        out.swap(next);
    }
    return out;
}

// REMoDNaV labels via its Python package; empty vectors + a message when it
// cannot run.
std::vector<std::vector<uint8_t>> remodnav_labels(const std::vector<fovea::bench::Recording>& recs,
                                                  const std::vector<std::string>& paths, const std::string& python,
                                                  std::string* why) {
    std::vector<std::vector<uint8_t>> out(recs.size());
    const std::string script = std::string(FOVEA_SOURCE_DIR) + "/bench/remodnav_labels.py";
    if (!std::filesystem::exists(python)) { *why = "no Python at " + python + " (run scripts/bootstrap.sh)"; return out; }
    const std::string tmp = (std::filesystem::temp_directory_path() / ("fovea-remodnav-" + std::to_string(getpid()) + ".bin")).string();
    std::vector<std::string> argv = {python, script, tmp};
    argv.insert(argv.end(), paths.begin(), paths.end());
    const int st = fovea::bench::run_status(argv);
    if (st != 0) {
        *why = st == 3 ? "remodnav is not installed in " + python + " (scripts/bootstrap.sh installs it)"
                       : "remodnav_labels.py failed (exit " + std::to_string(st) + ")";
        std::filesystem::remove(tmp);
        return out;
    }
    std::ifstream in(tmp, std::ios::binary);
    for (size_t i = 0; i < recs.size(); ++i) {
        out[i].resize(recs[i].t.size());
        in.read(reinterpret_cast<char*>(out[i].data()), std::streamsize(out[i].size()));
    }
    const bool ok = bool(in) && in.peek() == EOF;
    std::filesystem::remove(tmp);
    if (!ok) { *why = "remodnav_labels.py wrote the wrong number of labels"; return std::vector<std::vector<uint8_t>>(recs.size()); }
    return out;
}

} // namespace

int main(int argc, char** argv) {
    fovea::bench::Args a(argc, argv, {"data", "json", "set", "labels-out", "no-cv", "python"});
    const std::string dir = a.str("data", "");
    if (dir.empty()) fovea::bench::Args::fail("--data DIR is required (e.g. ../shared/data/andersson2017)");
    fovea::EventDetectorParams p;
    auto table = param_table(p);
    std::stringstream sets(a.str("set", ""));
    for (std::string kv; std::getline(sets, kv, ',');) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos || !table.count(kv.substr(0, eq)))
            fovea::bench::Args::fail("--set: unknown parameter '" + kv + "'");
        *table[kv.substr(0, eq)] = std::atof(kv.c_str() + eq + 1);
    }
    std::vector<fovea::bench::Recording> recs;
    try {
        recs = fovea::bench::load_dir(dir);
    } catch (const std::exception& e) {
        fovea::bench::Args::fail(e.what());
    }
    if (recs.empty()) fovea::bench::Args::fail(dir + ": no recordings in img/, dots/ or video/");
    std::vector<std::string> paths; // load_dir's order
    for (auto& r : recs) paths.push_back((std::filesystem::path(dir) / r.stimulus / (r.name + ".tsv")).string());

    size_t total = 0, events = 0;
    std::vector<std::vector<uint8_t>> det, iv, id;
    for (auto& r : recs) {
        total += r.t.size();
        det.push_back(detect(r, p, &events));
        std::vector<double> xd(r.x.size()), yd(r.y.size());
        for (size_t i = 0; i < r.x.size(); ++i) {
            xd[i] = r.geo.x_deg(r.x[i]);
            yd[i] = r.geo.y_deg(r.y[i]);
        }
        iv.push_back(fovea::bench::ivt(xd, yd, r.fs));
        id.push_back(fovea::bench::idt(xd, yd, r.fs));
    }
    if (a.has("labels-out")) { // detector labels, one byte per sample, files in load order
        std::FILE* f = std::fopen(a.str("labels-out", "").c_str(), "wb");
        if (!f) fovea::bench::Args::fail("--labels-out: cannot write");
        for (auto& l : det) std::fwrite(l.data(), 1, l.size(), f);
        std::fclose(f);
    }
    // Speed: median of 15 timed passes over all recordings.
    std::vector<double> ns, wall;
    for (int rep = 0; rep < 15; ++rep) {
        const double t0 = fovea::bench::cpu_ns(), w0 = fovea::bench::now_ns();
        for (auto& r : recs) detect(r, p, nullptr);
        ns.push_back((fovea::bench::cpu_ns() - t0) / double(total));
        wall.push_back((fovea::bench::now_ns() - w0) / double(total));
    }
    json out = kappas(recs, det);
    { // the moving-stimulus preset, same data (in-sample)
        fovea::EventDetectorParams mp = fovea::EventDetectorParams::moving_stimuli();
        std::vector<std::vector<uint8_t>> ml;
        for (auto& r : recs) ml.push_back(detect(r, mp, nullptr));
        out["moving_preset"] = kappas(recs, ml);
        out["event_level"]["fovea_moving_preset"] = event_scores(recs, &ml, false);
    }
    out["ns_per_sample"] = std::round(fovea::bench::median(ns) * 10) / 10;
    out["info"]["ns_per_sample_p90"] = std::round(fovea::bench::percentile(ns, 90) * 10) / 10;
    out["info"]["wall_ns_per_sample_median"] = std::round(fovea::bench::median(wall) * 10) / 10;
    out["baselines"]["ivt"] = kappas(recs, iv);
    out["baselines"]["idt"] = kappas(recs, id);
    std::vector<std::vector<uint8_t>> human_mn;
    for (auto& r : recs) human_mn.push_back(r.mn);
    { // MN's labels against RA's (counted once each way, as the detector's)
        json h;
        for (const char* stim : {"img", "dots", "video"}) {
            fovea::bench::KappaCounts k[6];
            for (auto& r : recs)
                if (r.stimulus == stim)
                    for (size_t s = 0; s < r.mn.size(); ++s)
                        for (int c = 1; c <= 5; ++c) k[c].add(r.mn[s] == c, r.ra[s] == c);
            for (int c = 1; c <= 5; ++c) h[stim][kClassName[c]] = std::round(k[c].kappa() * 1000) / 1000;
        }
        out["baselines"]["human_mn_vs_ra"] = h;
    }
    out["event_level"]["fovea"] = event_scores(recs, &det, false);
    out["event_level"]["human_mn_vs_ra"] = event_scores(recs, nullptr, true);

    const std::string python = a.str("python", fovea::bench::self_dir() + "/../venv/bin/python");
    std::string why;
    const auto rem = remodnav_labels(recs, paths, python, &why);
    if (why.empty()) {
        out["baselines"]["remodnav"] = kappas(recs, rem);
        out["event_level"]["remodnav"] = event_scores(recs, &rem, false);
    } else {
        out["baselines"]["remodnav_skipped"] = why;
        std::fprintf(stderr, "fovea-bench-events: REMoDNaV row skipped: %s\n", why.c_str());
    }

    if (!a.has("no-cv")) {
        const auto grid = make_grid(p);
        std::vector<std::vector<fovea::bench::RecordingCounts>> counts(grid.size());
        std::vector<std::vector<std::vector<uint8_t>>> glabels(grid.size());
        for (size_t g = 0; g < grid.size(); ++g)
            for (auto& r : recs) {
                glabels[g].push_back(detect(r, grid[g].p, nullptr));
                counts[g].push_back(fovea::bench::count_kappa(glabels[g].back(), r));
            }
        const fovea::bench::Objective all_obj{{"img", "dots", "video"}, {1, 2, 3, 4}};
        auto any = [](const fovea::bench::Recording&) { return true; };
        const std::vector<bool> everyone(recs.size(), true);
        json& cv = out["cv"];
        cv["scheme"] = "leave-one-participant-out";
        cv["grid_points"] = grid.size();
        cv["objective"] = "mean kappa over fixation, saccade, PSO, pursuit x img, dots, video, pooled over the training recordings";
        const size_t g_all = fovea::bench::best_point(counts, recs, everyone, all_obj);
        cv["all_data_choice"] = grid[g_all].desc;
        cv["all_data_choice_in_sample"] = kappas(recs, glabels[g_all]);
        // One setting for every stimulus.
        const auto one = fovea::bench::leave_one_participant_out(counts, recs, all_obj, any);
        std::vector<std::vector<uint8_t>> cvl(recs.size());
        for (size_t r = 0; r < recs.size(); ++r) cvl[r] = glabels[one.pick[r]][r];
        cv["kappa"] = kappas(recs, cvl);
        cv["event_level"] = event_scores(recs, &cvl, false);
        for (auto& [part, g] : one.by_fold) cv["chosen"][part] = grid[g].desc;
        // Stimulus-aware: one setting chosen on image recordings only, one on
        // dots + video (the experimenter tells the detector which is shown).
        const fovea::bench::Objective still_obj{{"img"}, {1, 2, 3, 4}}, moving_obj{{"dots", "video"}, {1, 2, 3, 4}};
        auto is_img = [](const fovea::bench::Recording& r) { return r.stimulus == "img"; };
        auto is_mov = [](const fovea::bench::Recording& r) { return r.stimulus != "img"; };
        const auto st = fovea::bench::leave_one_participant_out(counts, recs, still_obj, is_img);
        const auto mv = fovea::bench::leave_one_participant_out(counts, recs, moving_obj, is_mov);
        std::vector<std::vector<uint8_t>> awl(recs.size());
        for (size_t r = 0; r < recs.size(); ++r) awl[r] = glabels[is_img(recs[r]) ? st.pick[r] : mv.pick[r]][r];
        cv["stimulus_aware"]["kappa"] = kappas(recs, awl);
        cv["stimulus_aware"]["event_level"] = event_scores(recs, &awl, false);
        std::vector<bool> img_only(recs.size()), mov_only(recs.size());
        for (size_t r = 0; r < recs.size(); ++r) { img_only[r] = is_img(recs[r]); mov_only[r] = !img_only[r]; }
        cv["stimulus_aware"]["all_data_choice_still"] = grid[fovea::bench::best_point(counts, recs, img_only, still_obj)].desc;
        cv["stimulus_aware"]["all_data_choice_moving"] = grid[fovea::bench::best_point(counts, recs, mov_only, moving_obj)].desc;
        for (auto& [part, g] : st.by_fold) cv["stimulus_aware"]["chosen_still"][part] = grid[g].desc;
        for (auto& [part, g] : mv.by_fold) cv["stimulus_aware"]["chosen_moving"][part] = grid[g].desc;
    }

    const json timing = out["info"];
    out["info"] = fovea::bench::run_info("events");
    for (auto& [k, v] : timing.items()) out["info"][k] = v;
    out["info"]["recordings"] = recs.size();
    out["info"]["samples"] = total;
    out["info"]["events"] = events;
    out["info"]["note"] = "ns_per_sample: median thread CPU time of 15 passes over all recordings, including the bench sink's label bookkeeping";
    std::printf("%s\n", out.dump(1).c_str());
    return 0;
}

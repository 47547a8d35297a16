// fovea-bench-events: sample-level Cohen's kappa of the online event detector
// (and of I-VT / I-DT baselines) on hand-labelled recordings in the layout of
// ../shared/data/andersson2017, one class against the rest, pooled over all
// recordings of a stimulus type, against both coders' labels concatenated
// (Andersson et al. 2017), plus ns per sample of the detector.
// Options: --data DIR (required) --json  --set name=value (detector
// parameter override, repeatable via comma: --set noise_factor=4,pso_factor=.5)
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "andersson_data.h"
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
            {"pso_factor", &p.pso_factor}, {"offset_fraction", &p.offset_fraction}, {"pso_quiet_ms", &p.pso_quiet_ms}, {"resume_fraction", &p.resume_fraction}, {"min_blink_ms", &p.min_blink_ms},
            {"blink_pre_ms", &p.blink_pre_ms}, {"blink_post_ms", &p.blink_post_ms},
            {"pursuit_dps", &p.pursuit_dps}, {"pursuit_back_ms", &p.pursuit_back_ms}, {"pursuit_ahead_ms", &p.pursuit_ahead_ms},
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

const char* kClass[] = {"", "fixation", "saccade", "pso", "pursuit", "blink"};

// kappa[stimulus][class] for one labelling of every recording.
json kappas(const std::vector<fovea::bench::Recording>& recs, const std::vector<std::vector<uint8_t>>& labels) {
    json out;
    for (const char* stim : {"img", "dots", "video"}) {
        fovea::bench::KappaCounts k[6];
        bool any = false;
        for (size_t i = 0; i < recs.size(); ++i) {
            if (recs[i].stimulus != stim) continue;
            any = true;
            for (size_t s = 0; s < labels[i].size(); ++s)
                for (int c = 1; c <= 5; ++c) {
                    k[c].add(labels[i][s] == c, recs[i].mn[s] == c);
                    k[c].add(labels[i][s] == c, recs[i].ra[s] == c);
                }
        }
        if (!any) continue;
        for (int c = 1; c <= 5; ++c) out[stim][kClass[c]] = std::round(k[c].kappa() * 1000) / 1000;
    }
    return out;
}

} // namespace

int main(int argc, char** argv) {
    fovea::bench::Args a(argc, argv, {"data", "json", "set", "labels-out"});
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
    out["ns_per_sample"] = std::round(fovea::bench::median(ns) * 10) / 10;
    out["info"]["ns_per_sample_p90"] = std::round(fovea::bench::percentile(ns, 90) * 10) / 10;
    out["info"]["wall_ns_per_sample_median"] = std::round(fovea::bench::median(wall) * 10) / 10;
    out["baselines"]["ivt"] = kappas(recs, iv);
    out["baselines"]["idt"] = kappas(recs, id);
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

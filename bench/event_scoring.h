// Scoring of per-sample event labels against hand labels, for the events
// bench and its tests.
//  - Sample level: Cohen's kappa of one class against the rest, pooled over
//    recordings (Andersson et al. 2017), kept as counts per recording so that
//    cross-validation can sum any subset (bench/event_cv.h).
//  - Event level (Hooge et al. 2018): events are runs of one class; a human
//    event and a detected event of the same class match when they overlap in
//    time, taken greedily in time order, each event matched at most once
//    (the earliest overlapping candidate first). Event F1 = 2·TP / (detected
//    + human events); onset and offset error = detected − human time of each
//    matched pair (ms), reported as median absolute and mean signed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "andersson_data.h"

namespace fovea::bench {

constexpr int kClasses = 6; // EyeClass codes 0..5; 1..5 are scored
inline const char* const kClassName[kClasses] = {"", "fixation", "saccade", "pso", "pursuit", "blink"};

// Kappa counts of one recording, per class, against both coders.
struct RecordingCounts {
    KappaCounts k[kClasses];
    void add(const KappaCounts& o, int c) {
        k[c].n += o.n;
        k[c].a += o.a;
        k[c].b += o.b;
        k[c].ab += o.ab;
    }
};

inline RecordingCounts count_kappa(const std::vector<uint8_t>& alg, const Recording& r) {
    RecordingCounts out;
    for (size_t s = 0; s < alg.size() && s < r.mn.size(); ++s)
        for (int c = 1; c < kClasses; ++c) {
            out.k[c].add(alg[s] == c, r.mn[s] == c);
            out.k[c].add(alg[s] == c, r.ra[s] == c);
        }
    return out;
}

struct Run {
    int64_t a, b; // samples [a, b)
};

inline std::vector<Run> runs_of(const std::vector<uint8_t>& l, int c) {
    std::vector<Run> out;
    for (size_t i = 0; i < l.size();) {
        if (l[i] != c) { ++i; continue; }
        size_t j = i;
        while (j < l.size() && l[j] == c) ++j;
        out.push_back({int64_t(i), int64_t(j)});
        i = j;
    }
    return out;
}

// Event-level tallies for one class (sums over recordings and coders).
struct EventCounts {
    double tp = 0, detected = 0, human = 0;
    std::vector<double> onset_ms, offset_ms; // detected − human, matched pairs
    void merge(const EventCounts& o) {
        tp += o.tp;
        detected += o.detected;
        human += o.human;
        onset_ms.insert(onset_ms.end(), o.onset_ms.begin(), o.onset_ms.end());
        offset_ms.insert(offset_ms.end(), o.offset_ms.begin(), o.offset_ms.end());
    }
    double f1() const { return detected + human > 0 ? 2 * tp / (detected + human) : NAN; }
};

inline EventCounts match_events(const std::vector<uint8_t>& alg, const std::vector<uint8_t>& hum, int c, double fs) {
    EventCounts e;
    const auto d = runs_of(alg, c), h = runs_of(hum, c);
    e.detected = double(d.size());
    e.human = double(h.size());
    size_t j = 0; // detected events before j can no longer overlap a later human event
    const double ms = 1e3 / fs;
    for (const Run& hr : h) {
        while (j < d.size() && d[j].b <= hr.a) ++j;
        if (j < d.size() && d[j].a < hr.b) { // overlaps: match, consume it
            e.tp += 1;
            e.onset_ms.push_back(double(d[j].a - hr.a) * ms);
            e.offset_ms.push_back(double(d[j].b - hr.b) * ms);
            ++j;
        }
    }
    return e;
}

inline double median_abs(std::vector<double> v) {
    if (v.empty()) return NAN;
    for (double& x : v) x = std::fabs(x);
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    return v[m];
}

inline double mean_of(const std::vector<double>& v) {
    if (v.empty()) return NAN;
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
}

} // namespace fovea::bench

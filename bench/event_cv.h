// Cross-validated parameter choice for the event detector: every grid point
// is run once on every recording; each fold picks the grid point with the
// best objective on its training recordings only and labels its held-out
// recordings with it. Folds: leave one participant out (the recording name's
// prefix before '_', e.g. UH21: the same person's image, dots and video
// recordings are held out together).
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "event_scoring.h"

namespace fovea::bench {

inline std::string participant_of(const std::string& name) { return name.substr(0, name.find('_')); }

// Pooled kappa of class c over the recordings selected by use[r] of one stimulus.
inline double pooled_kappa(const std::vector<RecordingCounts>& counts, const std::vector<Recording>& recs,
                           const std::vector<bool>& use, const std::string& stim, int c) {
    KappaCounts k;
    bool any = false;
    for (size_t r = 0; r < recs.size(); ++r)
        if (use[r] && recs[r].stimulus == stim) {
            k.n += counts[r].k[c].n;
            k.a += counts[r].k[c].a;
            k.b += counts[r].k[c].b;
            k.ab += counts[r].k[c].ab;
            any = true;
        }
    return any ? k.kappa() : NAN;
}

// Objective: mean kappa over the (stimulus, class) cells named, pooled over
// the training recordings; cells without training data are left out.
struct Objective {
    std::vector<std::string> stimuli;
    std::vector<int> classes;
    double operator()(const std::vector<RecordingCounts>& counts, const std::vector<Recording>& recs,
                      const std::vector<bool>& use) const {
        double s = 0;
        int n = 0;
        for (auto& st : stimuli)
            for (int c : classes) {
                const double k = pooled_kappa(counts, recs, use, st, c);
                if (std::isfinite(k)) { s += k; ++n; }
            }
        return n ? s / n : -1;
    }
};

inline size_t best_point(const std::vector<std::vector<RecordingCounts>>& counts, const std::vector<Recording>& recs,
                         const std::vector<bool>& use, const Objective& obj) {
    size_t best = 0;
    double bv = -2;
    for (size_t g = 0; g < counts.size(); ++g) {
        const double v = obj(counts[g], recs, use);
        if (v > bv + 1e-12) { bv = v; best = g; }
    }
    return best;
}

struct CvResult {
    std::vector<size_t> pick;               // per recording: grid point its fold chose
    std::map<std::string, size_t> by_fold;  // participant -> grid point
};

// restrict(r): the recordings this objective is about (others are neither
// trained on nor labelled: pick = SIZE_MAX).
inline CvResult leave_one_participant_out(const std::vector<std::vector<RecordingCounts>>& counts,
                                          const std::vector<Recording>& recs, const Objective& obj,
                                          const std::function<bool(const Recording&)>& restrict) {
    CvResult out;
    out.pick.assign(recs.size(), SIZE_MAX);
    std::set<std::string> parts;
    for (auto& r : recs)
        if (restrict(r)) parts.insert(participant_of(r.name));
    for (const auto& p : parts) {
        std::vector<bool> train(recs.size());
        for (size_t r = 0; r < recs.size(); ++r) train[r] = restrict(recs[r]) && participant_of(recs[r].name) != p;
        const size_t g = best_point(counts, recs, train, obj);
        out.by_fold[p] = g;
        for (size_t r = 0; r < recs.size(); ++r)
            if (restrict(recs[r]) && participant_of(recs[r].name) == p) out.pick[r] = g;
    }
    return out;
}

} // namespace fovea::bench

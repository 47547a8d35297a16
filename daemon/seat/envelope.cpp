#include "envelope.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace fovea {

EnvelopeCheck check_attitude(const SeatConfig& cfg, const double in[2]) {
    EnvelopeCheck r;
    for (int i = 0; i < 2; ++i) {
        const SeatAxisLimit& a = cfg.axis[i];
        if (!std::isfinite(in[i])) {
            r.verdict = EnvelopeVerdict::Refused;
            r.reason = fmt::format("{} target is not a finite number", kSeatAxisName[i]);
            return r;
        }
        const double cl = std::clamp(in[i], a.min, a.max);
        r.applied[i] = cl;
        if (cl == in[i]) continue;
        if (cfg.out_of_envelope == OutOfEnvelope::Refuse) {
            r.verdict = EnvelopeVerdict::Refused;
            r.reason = fmt::format("{} {:g} deg is outside the envelope [{:g}, {:g}] (out_of_envelope = refuse)",
                                   kSeatAxisName[i], in[i], a.min, a.max);
            return r;
        }
        r.verdict = EnvelopeVerdict::Clamped;
        r.reason += fmt::format("{}{} {:g} -> {:g} deg", r.reason.empty() ? "clamped to the envelope: " : "; ",
                                kSeatAxisName[i], in[i], cl);
    }
    return r;
}

} // namespace fovea

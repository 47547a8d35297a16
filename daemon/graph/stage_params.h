// Translating the daemon configuration into the stages' parameter structs.
#pragma once

#include "config.h"
#include "stages/event_detector.h"
#include "stages/gaze_filter.h"
#include "stages/metrics.h"
#include "stages/vergence.h"

namespace fovea {

// The configuration as one source's nodes see it: sized from that source's
// nominal rate (0 = the configured eye rate).
inline DaemonConfig at_rate(const DaemonConfig& c, double rate_hz) {
    DaemonConfig x = c;
    if (rate_hz > 0) x.eye_rate_hz = rate_hz;
    return x;
}

inline GazeFilterParams filter_params(const DaemonConfig& c) {
    GazeFilterParams p;
    const FilterConfig& f = c.filter;
    p.kind = f.kind == "moving_average" ? FilterKind::MovingAverage
             : f.kind == "kalman"       ? FilterKind::Kalman
             : f.kind == "stampe"       ? FilterKind::Stampe
             : f.kind == "none"         ? FilterKind::None
                                        : FilterKind::OneEuro;
    p.one_euro = {f.mincutoff_hz, f.beta_per_deg, f.dcutoff_hz, c.eye_rate_hz};
    p.moving_average_n = size_t(f.moving_average_n);
    p.kalman.q = f.kalman_q;
    p.kalman.r = f.kalman_r;
    p.kalman.rate_hz = c.eye_rate_hz;
    p.geometry = c.screen;
    return p;
}

inline VergenceParams vergence_params(const DaemonConfig& c) {
    VergenceParams p;
    const VergenceConfig& v = c.vergence;
    p.method = v.method == "ray_midpoint"       ? VergenceMethod::RayMidpoint
               : v.method == "screen_disparity" ? VergenceMethod::ScreenDisparity
                                                : VergenceMethod::Filtered;
    p.geometry = c.screen;
    p.ipd_m = v.ipd_m;
    p.direction_filter.rate_hz = p.vergence_filter.rate_hz = c.eye_rate_hz;
    for (int i = 0; i < 3; ++i) {
        p.tracker_offset_m[i] = v.tracker_offset_m[i];
        p.eyes_in_sensor_m[i] = v.eyes_in_sensor_m[i];
    }
    return p;
}

inline EventDetectorParams event_params(const DaemonConfig& c) {
    // The setting cross-validated for the stimulus (docs/accuracy.md §4): no
    // online switch tells moving stimuli from still ones, the experimenter does.
    EventDetectorParams p = c.events.stimulus == "moving" ? EventDetectorParams::moving_stimuli() : EventDetectorParams{};
    p.geometry = c.screen;
    p.eye = c.events.eye == "left"    ? EventDetectorParams::Eye::Left
            : c.events.eye == "right" ? EventDetectorParams::Eye::Right
                                      : EventDetectorParams::Eye::Average;
    p.rate_hz = c.eye_rate_hz;
    p.delay_ms = c.events.delay_ms;
    return p;
}

inline MetricsParams metrics_params(const DaemonConfig& c) {
    MetricsParams p;
    p.window_s = c.events.metrics_window_s;
    p.update_hz = c.events.metrics_update_hz;
    p.input_rate_hz = c.eye_rate_hz;
    return p;
}

} // namespace fovea

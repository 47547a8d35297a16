// Gaze from a running fovead through libfovea (shared memory): filtered gaze
// (FOVEA_STREAM_GAZE_FILTERED) for focus, raw (FOVEA_STREAM_GAZE) for the red
// marker, saccade events to freeze focus, metrics for the observer view, and
// gaze.predicted for the gaze at display time (display_gaze.h).
#pragma once

#include "gaze_source.h"

#include <memory>
#include <string>

namespace fovea::render {

class DisplayErrorLog;

struct DaemonGazeOptions {
    double predict_ms = 0;         // > 0: GazeState::display = gaze.predicted at poll + this
    DisplayErrorLog* log = nullptr; // records every poll and the truth twin's samples
    std::string truth_stream = "gaze@truth"; // the noise-free twin device (log only)
    std::string runtime_dir;                 // empty: fovea_open's default ($FOVEA_RUNTIME_DIR, ...)
};

// Throws std::runtime_error when built without libfovea or when no daemon runs.
std::unique_ptr<GazeSource> make_daemon_gaze_source(const DaemonGazeOptions& o = {});

} // namespace fovea::render

// Gaze from a running fovead through libfovea (shared memory): filtered gaze
// (FOVEA_STREAM_GAZE_FILTERED) for focus, raw (FOVEA_STREAM_GAZE) for the red
// marker, saccade events to freeze focus, metrics for the observer view.
#pragma once

#include "gaze_source.h"

#include <memory>

namespace fovea::render {

// Throws std::runtime_error when built without libfovea or when no daemon runs.
std::unique_ptr<GazeSource> make_daemon_gaze_source();

} // namespace fovea::render

// The configuration of a replay daemon (`fovea replay`): the recorded
// session's own configuration (screen, filter, vergence, events: so the
// derived streams are computed as they were), its devices replaced by one
// xdf_replay source, and UDP on the port asked for.
#pragma once

#include <string>

#include "sessions/xdf/outline.h"

namespace fovea::sessions {

struct ReplaySettings {
    std::string path;   // absolute path of the recording
    double speed = 1;   // 0: as fast as possible
    bool loop = false;
    bool paused = false;
    int udp_port = 0;   // 0: any free port
};

// Throws std::runtime_error when the recorded configuration does not parse.
std::string replay_config(const xdf::Outline &rec, const ReplaySettings &s);

} // namespace fovea::sessions

// The replay source's codec: an XDF recording (sessions/xdf) back into the
// protocol records it was made from (sessions/channels), in time order.
// Pure: no clock, no daemon; fovea-sim, tests and the adaptor share it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fovea_protocol.h"

namespace fovea::replay {

struct ReplayScript {
    std::vector<fovea_gaze_sample> gaze; // by recorded t_host_ns
    std::vector<fovea_head_pose> head;
    int64_t t0_ns = 0, t1_ns = 0;        // first and last recorded t_host_ns over both
    std::vector<std::string> problems;   // the reader's (a truncated file plays up to its last chunk)
    std::vector<std::string> streams;    // every stream name the file holds
};

// Throws std::runtime_error naming the file and what is wrong: not XDF, or
// neither stream present (with the streams it has), or a stream whose
// channels are not Fovea's gaze/head layout. An empty name skips that stream.
ReplayScript load_replay(const std::string &path, const std::string &gaze_stream = "gaze",
                         const std::string &head_stream = "head");

// The index of the next record to play: gaze (true) or head (false),
// whichever was recorded first; false/false when both are done.
struct Cursor {
    size_t gaze = 0, head = 0;
    bool done(const ReplayScript &s) const { return gaze >= s.gaze.size() && head >= s.head.size(); }
    bool next_is_gaze(const ReplayScript &s) const
    {
        if (head >= s.head.size()) return true;
        if (gaze >= s.gaze.size()) return false;
        return s.gaze[gaze].h.t_host_ns <= s.head[head].h.t_host_ns;
    }
};

} // namespace fovea::replay

// A recording's streams without their samples, learnt in one streaming pass
// (memory: one chunk, whatever the length of the file): what `fovea replay`
// needs before it starts (the stream headers, how many samples, the time
// span, the problems of a damaged file).
#pragma once

#include "sessions/xdf/reader.h"

namespace fovea::xdf {

struct StreamOutline {
    Stream header;            // header, footer; no samples
    uint64_t samples = 0;
    double t_min = 0, t_max = 0; // over its samples' time stamps (0 when none)
};

struct Outline {
    std::string file_header_xml;
    std::vector<StreamOutline> streams;
    std::vector<std::string> problems; // as Recording::problems
    uint64_t bytes = 0, bytes_read = 0;

    const StreamOutline *find(std::string_view name) const;
    // "gaze, head, events", or "no streams": for messages that list them.
    std::string stream_names() const;
};

// Throws Error naming the path, as read_file() does.
Outline read_outline(const std::string &path);

} // namespace fovea::xdf

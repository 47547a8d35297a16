// The metadata of a Fovea stream as an XDF/LSL stream description: type,
// channel labels and units, nominal rate, a source_id stable across daemon
// restarts (host, runtime folder, stream name: so LabRecorder reconnects),
// and under desc/fovea the daemon's identity, its configuration as read and
// the active calibration (from the control socket's `session` query).
#pragma once

#include "sessions/channels/record_channels.h"
#include "sessions/xdf/stream_info.h"

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace fovea::sessions {

struct StreamSource {
    uint32_t id = 0;
    std::string name;
    uint32_t record_type = 0;
    uint32_t record_size = 0;
};

std::string host_name();
// "fovea/HOST/RUNTIME_DIR/STREAM": the same for the same daemon and stream after any restart.
std::string source_id(const std::string &host, const std::string &runtime_dir, const std::string &stream);

// The desc/fovea fields of a stream (tag, text): its id and record type, the
// daemon, its configuration as read and the active calibration (JSON).
std::vector<std::pair<std::string, std::string>> fovea_fields(const StreamSource &s, const nlohmann::json &session,
                                                             const nlohmann::json &status);

// session: the `session` reply ({config, calibration, daemon}); status: the
// `status` reply (devices for the nominal rates). Throws std::runtime_error for
// a record type without a channel layout.
xdf::StreamInfo stream_info(const StreamSource &s, const nlohmann::json &session, const nlohmann::json &status,
                            double created_at);

} // namespace fovea::sessions

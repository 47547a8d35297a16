// A stream's metadata and its XML, laid out as liblsl's stream_info::as_xml()
// (what LabRecorder stores in a StreamHeader): the fixed fields, then <desc>
// with the channel list (label, unit, type) and any extra description.
#pragma once

#include "sessions/xdf/format.h"

#include <string>
#include <vector>

namespace fovea::xdf {

struct Channel {
    std::string label;
    std::string unit;
    std::string type;
};

struct StreamInfo {
    std::string name;
    std::string type;
    uint32_t channel_count = 0;
    double nominal_srate = 0; // 0: irregular
    Format format = Format::double64;
    std::string source_id;
    std::string hostname;
    std::string uid;
    std::string session_id = "default";
    double created_at = 0;
    std::vector<Channel> channels; // empty, or channel_count entries
    std::string desc_xml;          // further children of <desc>, already XML (see xml_escape)
};

std::string xml_escape(std::string_view text);
// Throws Error when channels is neither empty nor channel_count long.
std::string stream_header_xml(const StreamInfo &info);

} // namespace fovea::xdf

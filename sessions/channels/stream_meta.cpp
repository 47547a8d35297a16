#include "sessions/channels/stream_meta.h"

#include "fovea_protocol.h"
#include "fovea_seat.h"

#include <algorithm>
#include <stdexcept>
#include <unistd.h>

namespace fovea::sessions {

std::string host_name()
{
    char h[256] = {};
    if (gethostname(h, sizeof h - 1) != 0) return "localhost";
    return h;
}

std::string source_id(const std::string &host, const std::string &runtime_dir, const std::string &stream)
{
    return "fovea/" + host + "/" + runtime_dir + "/" + stream;
}

namespace {

// The device a stream's samples come from: the one that lists the stream as
// its own, else the one after '@', else the primary eye (derived gaze streams).
std::string device_of(const StreamSource &s, const nlohmann::json &status)
{
    for (const auto &d : status.value("devices", nlohmann::json::array())) {
        const auto streams = d.value("streams", nlohmann::json::array());
        if (std::find(streams.begin(), streams.end(), s.name) != streams.end()) return d.value("name", "");
    }
    const size_t at = s.name.find('@');
    if (at != std::string::npos) return s.name.substr(at + 1);
    return status.value("daemon", nlohmann::json::object()).value("primary_eye", "");
}

// Regular streams have their device's rate; events, metrics, status are irregular (0).
double nominal_rate(const StreamSource &s, const nlohmann::json &status)
{
    switch (s.record_type) {
    case FOVEA_REC_EVENT:
    case FOVEA_REC_METRICS:
    case FOVEA_REC_DEVICE_STATUS: return 0;
    default: break;
    }
    const std::string dev = device_of(s, status);
    for (const auto &d : status.value("devices", nlohmann::json::array()))
        if (d.value("name", "") == dev) return d.value("nominal_rate_hz", 0.0);
    return 0;
}

} // namespace

std::vector<std::pair<std::string, std::string>> fovea_fields(const StreamSource &s, const nlohmann::json &session,
                                                             const nlohmann::json &status)
{
    const nlohmann::json daemon = session.value("daemon", nlohmann::json::object());
    const nlohmann::json config = session.value("config", nlohmann::json::object());
    return {{"stream_id", std::to_string(s.id)},
            {"record_type", std::to_string(s.record_type)},
            {"record_size", std::to_string(s.record_size)},
            {"time_base", "CLOCK_MONOTONIC seconds (the clock of liblsl's local_clock on Linux)"},
            {"daemon_version", daemon.value("version", "")},
            {"generation", std::to_string(daemon.value("generation", uint64_t{0}))},
            {"runtime_dir", daemon.value("runtime_dir", "")},
            {"device", device_of(s, status)},
            {"config_source", config.value("source", "")},
            {"config", config.value("text", "")},
            {"calibration", session.value("calibration", nlohmann::json::object()).dump()}};
}

xdf::StreamInfo stream_info(const StreamSource &s, const nlohmann::json &session, const nlohmann::json &status,
                            double created_at)
{
    const RecordLayout *l = layout_for(s.record_type);
    if (!l)
        throw std::runtime_error("stream \"" + s.name + "\" has record type " + std::to_string(s.record_type) +
                                 ", which this version cannot record");
    const nlohmann::json daemon = session.value("daemon", nlohmann::json::object());
    const std::string runtime_dir = daemon.value("runtime_dir", "");
    xdf::StreamInfo i;
    i.name = s.name;
    i.type = l->stream_type;
    i.channel_count = static_cast<uint32_t>(l->channels.size());
    i.format = l->text ? xdf::Format::string : xdf::Format::double64;
    i.nominal_srate = nominal_rate(s, status);
    i.hostname = host_name();
    i.source_id = source_id(i.hostname, runtime_dir, s.name);
    i.uid = i.source_id + "/" + std::to_string(daemon.value("generation", uint64_t{0}));
    i.created_at = created_at;
    for (const ChannelDef &c : l->channels) i.channels.push_back({c.label, c.unit, c.type});
    i.desc_xml = "\t\t<fovea>\n";
    for (const auto &[tag, text] : fovea_fields(s, session, status))
        i.desc_xml += "\t\t\t<" + tag + ">" + xdf::xml_escape(text) + "</" + tag + ">\n";
    i.desc_xml += "\t\t</fovea>\n";
    return i;
}

} // namespace fovea::sessions

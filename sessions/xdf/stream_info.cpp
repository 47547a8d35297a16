#include "sessions/xdf/stream_info.h"

#include <sstream>

namespace fovea::xdf {

std::string xml_escape(std::string_view text)
{
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string stream_header_xml(const StreamInfo &info)
{
    if (!info.channels.empty() && info.channels.size() != info.channel_count)
        throw Error("stream " + info.name + ": " + std::to_string(info.channels.size()) + " channel descriptions for " +
                    std::to_string(info.channel_count) + " channels");
    std::ostringstream x;
    x.precision(17);
    auto field = [&](const char *tag, std::string_view v) {
        x << "\t<" << tag << ">" << xml_escape(v) << "</" << tag << ">\n";
    };
    x << "<?xml version=\"1.0\"?>\n<info>\n";
    field("name", info.name);
    field("type", info.type);
    x << "\t<channel_count>" << info.channel_count << "</channel_count>\n";
    field("channel_format", format_name(info.format));
    field("source_id", info.source_id);
    x << "\t<nominal_srate>" << info.nominal_srate << "</nominal_srate>\n";
    x << "\t<version>1.1000000000000001</version>\n";
    x << "\t<created_at>" << info.created_at << "</created_at>\n";
    field("uid", info.uid);
    field("session_id", info.session_id);
    field("hostname", info.hostname);
    x << "\t<desc>\n";
    if (!info.channels.empty()) {
        x << "\t\t<channels>\n";
        for (const Channel &c : info.channels)
            x << "\t\t\t<channel>\n\t\t\t\t<label>" << xml_escape(c.label) << "</label>\n\t\t\t\t<unit>"
              << xml_escape(c.unit) << "</unit>\n\t\t\t\t<type>" << xml_escape(c.type) << "</type>\n\t\t\t</channel>\n";
        x << "\t\t</channels>\n";
    }
    x << info.desc_xml;
    x << "\t</desc>\n</info>\n";
    return x.str();
}

} // namespace fovea::xdf

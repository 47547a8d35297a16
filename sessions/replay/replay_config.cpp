#include "sessions/replay/replay_config.h"

#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace fovea::sessions {

std::string replay_config(const xdf::Outline &rec, const ReplaySettings &s)
{
    std::string recorded;
    for (const char *name : {"gaze", "head"})
        if (const xdf::StreamOutline *st = rec.find(name)) {
            recorded = st->header.info.text_at("desc/fovea/config");
            break;
        }
    toml::table t;
    if (!recorded.empty()) {
        try {
            t = toml::parse(std::string_view(recorded), std::string_view("recorded configuration"));
        } catch (const toml::parse_error &e) {
            throw std::runtime_error(std::string("the recording's configuration does not parse: ") +
                                     std::string(e.description()));
        }
    }
    t.erase("device");
    toml::table udp;
    if (const toml::table *u = t["udp"].as_table()) udp = *u;
    udp.insert_or_assign("port", s.udp_port);
    t.insert_or_assign("udp", udp);
    toml::table dev;
    dev.insert("name", "replay");
    dev.insert("driver", "xdf_replay");
    dev.insert("path", s.path);
    dev.insert("speed", s.speed);
    dev.insert("loop", s.loop);
    dev.insert("paused", s.paused);
    t.insert("device", toml::array{dev});
    std::ostringstream out;
    out << "# fovea replay of " << s.path << "\n" << t << "\n";
    return out.str();
}

} // namespace fovea::sessions

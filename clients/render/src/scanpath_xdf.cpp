// load_scanpath: a recording's scanpath through the XDF codec (sessions/xdf),
// the same reading as the Python side's fovea.scanpath.session: channels by
// the labels `fovea record` gives them (sessions/channels/record_channels.cpp;
// the flat names "point_world[0]", "h.t_host_ns" too), final fixation records only.
#include "scanpath.h"

#include "fovea_protocol.h"
#include "sessions/xdf/reader.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cmath>
#include <map>
#include <stdexcept>

namespace fovea::render {

namespace {

// Lower case, alphanumerics only, a trailing x/y/z as 0/1/2 ("point_world[0]" = "point_world_x").
std::string label_key(const std::string& label) {
    std::string k;
    for (char c : label)
        if (std::isalnum(static_cast<unsigned char>(c))) k += char(std::tolower(static_cast<unsigned char>(c)));
    if (k.size() > 1 && std::isalpha(static_cast<unsigned char>(k[k.size() - 2])) &&
        (k.back() == 'x' || k.back() == 'y' || k.back() == 'z'))
        k.back() = char('0' + (k.back() - 'x'));
    return k;
}

class Channels {
public:
    Channels(const xdf::Stream& s, const std::string& path) : s_(s), path_(path) {
        const auto labels = s.channel_labels();
        for (size_t i = 0; i < labels.size(); ++i)
            if (!labels[i].empty()) index_[label_key(labels[i])] = i;
    }
    // Whether a channel has one of the labels (alternatives separated by '|').
    bool has(const std::string& labels) const { return find(labels) != SIZE_MAX; }
    size_t col(const std::string& labels) const {
        const size_t c = find(labels);
        if (c == SIZE_MAX)
            throw std::runtime_error(path_ + ": stream '" + s_.name + "' has no channel '" +
                                     labels.substr(0, labels.find('|')) + "'");
        return c;
    }
    double at(size_t sample, const std::string& labels) const { return s_.value(sample, col(labels)); }
    // Host time of sample i: its t_host_ns channel, else the XDF time stamp.
    double t_ns(size_t i) const {
        return has(kTime) ? at(i, kTime) : s_.timestamps[i] * 1e9;
    }
    static constexpr const char* kTime = "t_host_ns|h.t_host_ns";

private:
    size_t find(const std::string& labels) const {
        for (size_t from = 0; from <= labels.size();) {
            const size_t bar = std::min(labels.find('|', from), labels.size());
            auto it = index_.find(label_key(labels.substr(from, bar - from)));
            if (it != index_.end()) return it->second;
            from = bar + 1;
        }
        return SIZE_MAX;
    }
    const xdf::Stream& s_;
    std::string path_;
    std::map<std::string, size_t> index_;
};

const xdf::Stream& need(const xdf::Recording& r, const std::string& name, const std::string& path,
                        const std::string& why) {
    if (const xdf::Stream* s = r.find(name)) return *s;
    std::string have;
    for (const auto& s : r.streams) have += (have.empty() ? "" : ", ") + s.name;
    throw std::runtime_error(path + ": no '" + name + "' stream, which " + why + " (streams recorded: " +
                             (have.empty() ? "none" : have) + ")");
}

} // namespace

ScanpathData load_scanpath(const std::string& path) {
    const xdf::Recording rec = xdf::read_file(path);
    const xdf::Stream& ev = need(rec, "events", path, "holds the fixations");
    const xdf::Stream& g3 = need(rec, "gaze.3d", path, "holds the 3D gaze");
    const Channels e(ev, path), g(g3, path);
    struct Span {
        double on, off;
        float dur_s;
    };
    std::vector<Span> spans;
    for (size_t i = 0; i < ev.sample_count(); ++i)
        if (e.at(i, "event_type") == double(FOVEA_EVENT_FIXATION) && e.at(i, "phase") == double(FOVEA_PHASE_OFFSET))
            spans.push_back({e.at(i, "onset_ns"), e.at(i, "offset_ns"), float(e.at(i, "duration_ms") / 1000.0)});
    const bool flags = g.has("flags|h.flags");
    ScanpathData out;
    for (const Span& sp : spans) {
        glm::dvec3 sum(0);
        int n = 0;
        for (size_t i = 0; i < g3.sample_count(); ++i) {
            const double t = g.t_ns(i);
            if (t < sp.on || t > sp.off) continue;
            if (flags) {
                const auto f = static_cast<uint32_t>(g.at(i, "flags|h.flags"));
                if (!(f & FOVEA_G3D_VALID) || !(f & FOVEA_G3D_WORLD)) continue;
            }
            const glm::dvec3 p(g.at(i, "world_x|point_world[0]"), g.at(i, "world_y|point_world[1]"),
                               g.at(i, "world_z|point_world[2]"));
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
            sum += p;
            ++n;
        }
        if (n) out.fixations.push_back({glm::vec3(sum / double(n)), sp.dur_s});
    }
    if (out.fixations.empty())
        throw std::runtime_error(path + ": " + std::to_string(spans.size()) +
                                 " fixations in 'events', none with a valid world point in 'gaze.3d'");
    if (const xdf::Stream* hs = rec.find("head")) {
        const Channels h(*hs, path);
        for (size_t i = 0; i < hs->sample_count(); ++i) {
            const glm::vec3 p(float(h.at(i, "position_x|position_m[0]")), float(h.at(i, "position_y|position_m[1]")),
                              float(h.at(i, "position_z|position_m[2]")));
            if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.head.push_back(p);
        }
    }
    return out;
}

} // namespace fovea::render

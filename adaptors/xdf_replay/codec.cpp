#include "xdf_replay/codec.h"

#include <algorithm>
#include <stdexcept>

#include "sessions/channels/record_channels.h"
#include "sessions/xdf/reader.h"

namespace fovea::replay {

namespace {

// The file's stream must carry exactly the channels Fovea records for this
// record type (same labels, same order), else its values would land in the
// wrong fields.
template <class Record>
std::vector<Record> rebuild(const xdf::Stream &s, uint32_t record_type, const std::string &path)
{
    const sessions::RecordLayout *l = sessions::layout_for(record_type);
    const auto labels = s.channel_labels();
    bool same = s.format != xdf::Format::string && labels.size() == l->channels.size();
    for (size_t i = 0; same && i < labels.size(); ++i) same = labels[i] == l->channels[i].label;
    if (!same)
        throw std::runtime_error(path + ": stream \"" + s.name +
                                 "\" does not have the channels of a Fovea recording (recorded by another tool?)");
    std::vector<Record> out(s.sample_count());
    const size_t n = l->channels.size();
    for (size_t i = 0; i < out.size(); ++i)
        sessions::from_values(*l, std::span<const double>(s.values.data() + i * n, n), &out[i]);
    std::stable_sort(out.begin(), out.end(), [](const Record &a, const Record &b) { return a.h.t_host_ns < b.h.t_host_ns; });
    return out;
}

} // namespace

ReplayScript load_replay(const std::string &path, const std::string &gaze_stream, const std::string &head_stream)
{
    xdf::Recording rec;
    try {
        rec = xdf::read_file(path);
    } catch (const xdf::Error &e) {
        throw std::runtime_error(e.what());
    }
    ReplayScript out;
    out.problems = rec.problems;
    for (const auto &s : rec.streams) out.streams.push_back(s.name);
    const xdf::Stream *g = gaze_stream.empty() ? nullptr : rec.find(gaze_stream);
    const xdf::Stream *h = head_stream.empty() ? nullptr : rec.find(head_stream);
    if (!g && !h) {
        std::string have;
        for (const auto &n : out.streams) have += (have.empty() ? "" : ", ") + n;
        throw std::runtime_error(path + ": the recording has no \"" + gaze_stream + "\" or \"" + head_stream +
                                 "\" stream to replay (it has: " + (have.empty() ? "no streams" : have) + ")");
    }
    if (g) out.gaze = rebuild<fovea_gaze_sample>(*g, FOVEA_REC_GAZE, path);
    if (h) out.head = rebuild<fovea_head_pose>(*h, FOVEA_REC_HEAD_POSE, path);
    if (out.gaze.empty() && out.head.empty())
        throw std::runtime_error(path + ": the recorded streams hold no samples");
    int64_t t0 = INT64_MAX, t1 = INT64_MIN;
    for (const auto &r : out.gaze) t0 = std::min(t0, r.h.t_host_ns), t1 = std::max(t1, r.h.t_host_ns);
    for (const auto &r : out.head) t0 = std::min(t0, r.h.t_host_ns), t1 = std::max(t1, r.h.t_host_ns);
    out.t0_ns = t0;
    out.t1_ns = t1;
    return out;
}

} // namespace fovea::replay

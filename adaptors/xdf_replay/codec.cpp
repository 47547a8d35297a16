#include "xdf_replay/codec.h"

#include <algorithm>
#include <stdexcept>

#include "sessions/channels/record_channels.h"

namespace fovea::replay {

namespace {

// The file's stream must carry exactly the channels Fovea records for this
// record type (same labels, same order), else its values would land in the
// wrong fields.
const sessions::RecordLayout *check_layout(const xdf::Stream &s, uint32_t record_type, const std::string &path)
{
    const sessions::RecordLayout *l = sessions::layout_for(record_type);
    const auto labels = s.channel_labels();
    bool same = s.format != xdf::Format::string && labels.size() == l->channels.size();
    for (size_t i = 0; same && i < labels.size(); ++i) same = labels[i] == l->channels[i].label;
    if (!same)
        throw std::runtime_error(path + ": stream \"" + s.name +
                                 "\" does not have the channels of a Fovea recording (recorded by another tool?)");
    return l;
}

size_t index_of(const xdf::Outline &o, const xdf::StreamOutline *s)
{
    return s ? static_cast<size_t>(s - o.streams.data()) : SIZE_MAX;
}

} // namespace

int64_t Timeline::offset(int64_t t)
{
    constexpr int64_t kMaxOffsetNs = int64_t(1) << 62;
    int64_t step = 0;
    if (!started_)
        started_ = true;
    else if (__builtin_sub_overflow(t, prev_, &step) || step > kMaxStepNs || step < -kMaxStepNs)
        step = 0, ++jumps_;
    prev_ = t;
    off_ = std::clamp(off_ + step, -kMaxOffsetNs, kMaxOffsetNs); // |off_| <= 2^62, |step| <= a day: no overflow
    return off_;
}

template <class Record> void TimeQueue<Record>::insert(const Record &r)
{
    if (begin_ > 0 && begin_ * 2 >= v_.size()) { // drop the played half (a move, no allocation)
        v_.erase(v_.begin(), v_.begin() + static_cast<ptrdiff_t>(begin_));
        begin_ = 0;
    }
    if (empty() || v_.back().h.t_host_ns <= r.h.t_host_ns) {
        v_.push_back(r);
        return;
    }
    auto it = std::upper_bound(v_.begin() + static_cast<ptrdiff_t>(begin_), v_.end(), r.h.t_host_ns,
                               [](int64_t t, const Record &x) { return t < x.h.t_host_ns; });
    v_.insert(it, r);
}

ReplayReader::ReplayReader(std::string path, const std::string &gaze_stream, const std::string &head_stream)
    : path_(std::move(path))
{
    outline_ = xdf::read_outline(path_); // xdf::Error is a std::runtime_error naming the file
    gaze_ = gaze_stream.empty() ? nullptr : outline_.find(gaze_stream);
    head_ = head_stream.empty() ? nullptr : outline_.find(head_stream);
    if (!gaze_ && !head_)
        throw std::runtime_error(path_ + ": the recording has no \"" + gaze_stream + "\" or \"" + head_stream +
                                 "\" stream to replay (it has: " + outline_.stream_names() + ")");
    if (gaze_) gaze_layout_ = check_layout(gaze_->header, FOVEA_REC_GAZE, path_);
    if (head_) head_layout_ = check_layout(head_->header, FOVEA_REC_HEAD_POSE, path_);
    if (gaze_count() == 0 && head_count() == 0) throw std::runtime_error(path_ + ": the recorded streams hold no samples");
    gaze_index_ = index_of(outline_, gaze_);
    head_index_ = index_of(outline_, head_);
    src_ = std::make_unique<xdf::Source>(path_);
    chunks_ = std::make_unique<xdf::ChunkReader>(*src_);
    // The first records are queued once the look-ahead is ready: the earliest
    // queued is the first next() returns, so t0 is known without consuming it
    // (and without reading the file's start twice).
    while (!ready()) read_chunk();
    if (!gaze_q_.empty()) t0_ns_ = gaze_q_.front().h.t_host_ns;
    if (!head_q_.empty() && (gaze_q_.empty() || head_q_.front().h.t_host_ns < t0_ns_))
        t0_ns_ = head_q_.front().h.t_host_ns;
}

ReplayReader::~ReplayReader() = default;

void ReplayReader::rewind()
{
    chunks_->rewind_to_first_samples(); // false: no samples read yet, nothing to go back over
    eof_ = false;
    gaze_q_.clear();
    head_q_.clear();
    newest_ = played_ = INT64_MIN;
    late_ = early_ = 0;
}

void ReplayReader::read_chunk()
{
    if (!chunks_->next(chunk_)) {
        eof_ = true;
        return;
    }
    if (chunk_.tag != xdf::Tag::samples || (chunk_.stream != gaze_index_ && chunk_.stream != head_index_)) return;
    const bool gaze = chunk_.stream == gaze_index_;
    const sessions::RecordLayout &l = gaze ? *gaze_layout_ : *head_layout_;
    const size_t n = l.channels.size();
    const std::vector<double> &v = chunk_.samples.values;
    for (size_t i = 0; i < v.size() / n; ++i) {
        const std::span<const double> values(v.data() + i * n, n);
        int64_t t = 0;
        if (gaze) {
            fovea_gaze_sample g;
            sessions::from_values(l, values, &g);
            gaze_q_.insert(g);
            t = g.h.t_host_ns;
        } else {
            fovea_head_pose p;
            sessions::from_values(l, values, &p);
            head_q_.insert(p);
            t = p.h.t_host_ns;
        }
        if (t < played_) ++late_;
        newest_ = std::max(newest_, t);
    }
}

// The earliest queued record can go: nothing later in the file can come
// before it, or the queue is at its bound.
bool ReplayReader::ready() const { return eof_ || queued() >= kMaxQueued || looked_ahead(); }

bool ReplayReader::looked_ahead() const
{
    if (gaze_q_.empty() && head_q_.empty()) return false;
    int64_t earliest = INT64_MAX;
    if (!gaze_q_.empty()) earliest = gaze_q_.front().h.t_host_ns;
    if (!head_q_.empty()) earliest = std::min(earliest, head_q_.front().h.t_host_ns);
    return newest_ > earliest && uint64_t(newest_) - uint64_t(earliest) >= uint64_t(kLookAheadNs);
}

bool ReplayReader::next(ReplayRecord &r)
{
    while (!ready()) read_chunk();
    if (gaze_q_.empty() && head_q_.empty()) return false;
    if (!eof_ && !looked_ahead()) ++early_;
    r.is_gaze = head_q_.empty() || (!gaze_q_.empty() && gaze_q_.front().h.t_host_ns <= head_q_.front().h.t_host_ns);
    if (r.is_gaze) {
        r.gaze = gaze_q_.front();
        gaze_q_.pop();
    } else {
        r.head = head_q_.front();
        head_q_.pop();
    }
    played_ = std::max(played_, r.t_host_ns());
    return true;
}

} // namespace fovea::replay

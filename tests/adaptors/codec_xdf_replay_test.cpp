// The replay codec reads a recording as it plays, merging gaze and head by
// t_host_ns with a bounded look-ahead. Truth: the whole file read at once
// (xdf::read_file) and sorted, as the replay did before it streamed.
#include "xdf_replay/codec.h"

#include "alloc_count.h"
#include "sessions/channels/record_channels.h"
#include "sessions/xdf/reader.h"
#include "sessions/xdf/writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <tuple>
#include <unistd.h>

namespace fs = std::filesystem;
namespace ss = fovea::sessions;
namespace xdf = fovea::xdf;
using fovea::replay::ReplayReader;
using fovea::replay::ReplayRecord;
using fovea::replay::Timeline;
using fovea::test::allocate_once;
using fovea::test::thread_allocations;

namespace {

std::string temp_path(const char *name)
{
    return (fs::temp_directory_path() / (std::string(name) + "-" + std::to_string(getpid()) + ".xdf")).string();
}

xdf::StreamInfo layout_info(const std::string &name, uint32_t record_type)
{
    const ss::RecordLayout *l = ss::layout_for(record_type);
    xdf::StreamInfo i;
    i.name = name;
    i.type = l->stream_type;
    i.channel_count = uint32_t(l->channels.size());
    for (const auto &c : l->channels) i.channels.push_back({c.label, c.unit, c.type});
    return i;
}

struct Chunk {
    std::vector<double> ts, values;
};

template <class Record> void add(Chunk &c, uint32_t type, const Record &r)
{
    const ss::RecordLayout *l = ss::layout_for(type);
    c.ts.push_back(double(r.h.t_host_ns) * 1e-9);
    c.values.resize(c.values.size() + l->channels.size());
    ss::to_values(*l, &r, c.values.data() + c.values.size() - l->channels.size());
}

fovea_gaze_sample gaze_at(int64_t t, uint64_t seq)
{
    fovea_gaze_sample g{};
    g.h.t_host_ns = t;
    g.h.seq = seq;
    g.eye[0].x_norm = float(seq) / 1000;
    return g;
}

fovea_head_pose head_at(int64_t t, uint64_t seq)
{
    fovea_head_pose p{};
    p.h.t_host_ns = t;
    p.h.seq = seq;
    p.position_m[0] = float(seq);
    return p;
}

// 20 s in 50 ms chunks as `fovea record` writes them, but with the head's
// chunk of each interval written one interval late, two gaze samples of
// each chunk swapped, head times that tie with gaze times; and, with
// late_head, one head record written 3 s after its time (beyond the look-ahead).
void write_session(const std::string &path, bool late_head)
{
    xdf::Writer w(path);
    const uint32_t g = w.add_stream(layout_info("gaze", FOVEA_REC_GAZE));
    const uint32_t h = w.add_stream(layout_info("head", FOVEA_REC_HEAD_POSE));
    const int64_t t0 = 5'000'000'000, ms = 1'000'000;
    Chunk pending_head;
    uint64_t gs = 0, hs = 0;
    for (int k = 0; k < 400; ++k) {
        Chunk gc, hc;
        std::vector<fovea_gaze_sample> gz;
        for (int i = 0; i < 25; ++i) gz.push_back(gaze_at(t0 + k * 50 * ms + i * 2 * ms, gs++));
        std::swap(gz[3], gz[4]);
        for (const auto &x : gz) add(gc, FOVEA_REC_GAZE, x);
        for (int i = 0; i < 5; ++i) {
            const bool is_late = late_head && k == 100 && i == 0;
            if (!is_late) add(hc, FOVEA_REC_HEAD_POSE, head_at(t0 + k * 50 * ms + i * 10 * ms, hs++));
        }
        if (late_head && k == 160) add(hc, FOVEA_REC_HEAD_POSE, head_at(t0 + 100 * 50 * ms, 999999));
        w.samples(g, gc.ts, gc.values);
        if (!pending_head.ts.empty()) w.samples(h, pending_head.ts, pending_head.values);
        pending_head = hc;
    }
    w.samples(h, pending_head.ts, pending_head.values);
    w.close();
}

using Key = std::tuple<int64_t, int, uint64_t>; // t_host_ns, gaze 0 / head 1, seq

std::vector<Key> whole_file_order(const std::string &path)
{
    const xdf::Recording rec = xdf::read_file(path);
    std::vector<std::pair<Key, size_t>> all; // stable: file order after the key
    for (const char *name : {"gaze", "head"}) {
        const xdf::Stream *s = rec.find(name);
        const bool gaze = std::string(name) == "gaze";
        const ss::RecordLayout *l = ss::layout_for(gaze ? FOVEA_REC_GAZE : FOVEA_REC_HEAD_POSE);
        for (size_t i = 0; i < s->sample_count(); ++i) {
            fovea_gaze_sample g;
            fovea_head_pose p;
            const std::span<const double> v(s->values.data() + i * s->channel_count, s->channel_count);
            gaze ? ss::from_values(*l, v, &g) : ss::from_values(*l, v, &p);
            const fovea_record_header &hd = gaze ? g.h : p.h;
            all.push_back({Key{hd.t_host_ns, gaze ? 0 : 1, hd.seq}, all.size()});
        }
    }
    std::stable_sort(all.begin(), all.end(), [](const auto &a, const auto &b) {
        return std::get<0>(a.first) != std::get<0>(b.first) ? std::get<0>(a.first) < std::get<0>(b.first)
                                                            : std::get<1>(a.first) < std::get<1>(b.first);
    });
    std::vector<Key> out;
    for (const auto &a : all) out.push_back(a.first);
    return out;
}

std::vector<Key> streamed_order(ReplayReader &r)
{
    std::vector<Key> out;
    for (ReplayRecord rec; r.next(rec);)
        out.push_back({rec.t_host_ns(), rec.is_gaze ? 0 : 1, rec.is_gaze ? rec.gaze.h.seq : rec.head.h.seq});
    return out;
}

TEST(XdfReplayCodec, PlaysInTheOrderOfTheWholeFileSorted)
{
    const std::string path = temp_path("replay-order");
    write_session(path, false);
    const std::vector<Key> want = whole_file_order(path);
    ReplayReader r(path);
    EXPECT_EQ(r.gaze_count(), 10000u);
    EXPECT_EQ(r.head_count(), 2000u);
    EXPECT_EQ(r.t0_ns(), std::get<0>(want.front()));
    const std::vector<Key> got = streamed_order(r);
    EXPECT_EQ(got, want);
    EXPECT_EQ(r.late(), 0u);
    r.rewind(); // a loop plays the same again
    EXPECT_EQ(streamed_order(r), want);
    fs::remove(path);
}

TEST(XdfReplayCodec, ARecordBeyondTheLookAheadIsPlayedWhenReadAndCounted)
{
    const std::string path = temp_path("replay-late");
    write_session(path, true);
    ReplayReader r(path);
    const std::vector<Key> got = streamed_order(r);
    EXPECT_EQ(got.size(), 12000u);
    EXPECT_EQ(r.late(), 1u);
    const auto late = std::find_if(got.begin(), got.end(), [](const Key &k) { return std::get<2>(k) == 999999; });
    ASSERT_NE(late, got.end());
    EXPECT_GT(std::get<0>(*(late - 1)), std::get<0>(*late) + 1'000'000'000); // played when it came, after later ones
    std::vector<Key> rest = got;
    rest.erase(rest.begin() + (late - got.begin()));
    EXPECT_TRUE(std::is_sorted(rest.begin(), rest.end())) << "everything else stays in time order";
    fs::remove(path);
}

TEST(XdfReplayCodec, RefusesWhatItCannotReplayNamingTheFile)
{
    const std::string path = temp_path("replay-refuse");
    auto message = [&] {
        try {
            ReplayReader r(path);
        } catch (const std::runtime_error &e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    {
        xdf::Writer w(path);
        xdf::StreamInfo i = layout_info("events", FOVEA_REC_GAZE);
        w.add_stream(i);
        w.close();
    }
    EXPECT_NE(message().find(path + ": the recording has no \"gaze\" or \"head\" stream to replay (it has: events)"),
              std::string::npos)
        << message();
    {
        xdf::Writer w(path);
        xdf::StreamInfo i = layout_info("gaze", FOVEA_REC_GAZE);
        i.channels[3].label = "something_else";
        w.add_stream(i);
        w.close();
    }
    EXPECT_NE(message().find("does not have the channels of a Fovea recording"), std::string::npos) << message();
    {
        xdf::Writer w(path);
        w.add_stream(layout_info("gaze", FOVEA_REC_GAZE));
        w.close();
    }
    EXPECT_NE(message().find("the recorded streams hold no samples"), std::string::npos) << message();
    fs::remove(path);
    EXPECT_NE(message().find("cannot open"), std::string::npos) << message();
}

// A loop's rewind seeks back in the open file: a pass after the first
// parses no header XML and allocates nothing, and plays the same records.
// The head stream's header comes after gaze samples, as a stream added
// while recording does: it is not taken for a second header on later passes.
TEST(XdfReplayCodec, ARewindPlaysTheSameAgainWithoutParsingOrAllocating)
{
    const std::string path = temp_path("replay-rewind");
    {
        xdf::Writer w(path);
        const uint32_t g = w.add_stream(layout_info("gaze", FOVEA_REC_GAZE));
        Chunk first;
        add(first, FOVEA_REC_GAZE, gaze_at(1'000'000'000, 0));
        w.samples(g, first.ts, first.values);
        const uint32_t h = w.add_stream(layout_info("head", FOVEA_REC_HEAD_POSE));
        for (int64_t k = 0; k < 100; ++k) {
            Chunk gc, hc;
            for (int64_t i = 0; i < 20; ++i)
                add(gc, FOVEA_REC_GAZE, gaze_at(1'002'000'000 + (k * 20 + i) * 2'000'000, uint64_t(1 + k * 20 + i)));
            add(hc, FOVEA_REC_HEAD_POSE, head_at(1'002'000'000 + k * 40'000'000, uint64_t(k)));
            w.samples(g, gc.ts, gc.values);
            w.samples(h, hc.ts, hc.values);
        }
        w.close();
    }
    const std::vector<Key> want = whole_file_order(path);
    ReplayReader r(path);
    std::vector<Key> got;
    got.reserve(want.size());
    auto pass = [&] {
        got.clear();
        r.rewind();
        for (ReplayRecord rec; r.next(rec);)
            got.push_back({rec.t_host_ns(), rec.is_gaze ? 0 : 1, rec.is_gaze ? rec.gaze.h.seq : rec.head.h.seq});
    };
    pass(); // the first pass grows the queues to their size
    EXPECT_EQ(got, want);
    const uint64_t before = thread_allocations();
    allocate_once();
    ASSERT_EQ(thread_allocations(), before + 1) << "the allocation counter does not count";
    for (int i = 0; i < 3; ++i) {
        const uint64_t at = thread_allocations();
        pass();
        EXPECT_EQ(thread_allocations() - at, 0u) << "pass " << i + 2;
        EXPECT_EQ(got, want) << "pass " << i + 2;
    }
    EXPECT_EQ(r.late(), 0u);
    fs::remove(path);
}

// All one time stamp (a damaged file): the look-ahead never fills in recorded
// time, so the queue stops at kMaxQueued records (plus the chunk being read)
// and every record still plays, counted as early.
TEST(XdfReplayCodec, TimesThatDoNotAdvanceQueueABoundedNumberOfRecords)
{
    const std::string path = temp_path("replay-stuck");
    constexpr int kChunk = 4000, kChunks = 8;
    {
        xdf::Writer w(path);
        const uint32_t g = w.add_stream(layout_info("gaze", FOVEA_REC_GAZE));
        for (int k = 0; k < kChunks; ++k) {
            Chunk c;
            for (int i = 0; i < kChunk; ++i) add(c, FOVEA_REC_GAZE, gaze_at(7'000'000'000, uint64_t(k * kChunk + i)));
            w.samples(g, c.ts, c.values);
        }
        w.close();
    }
    ReplayReader r(path);
    size_t most = r.queued(), played = 0;
    for (ReplayRecord rec; r.next(rec); ++played) {
        most = std::max(most, r.queued());
        EXPECT_EQ(rec.gaze.h.seq, played) << "a stable order for equal times";
    }
    EXPECT_EQ(played, size_t(kChunk * kChunks));
    EXPECT_LE(most, fovea::replay::kMaxQueued + kChunk);
    EXPECT_GT(r.early(), 0u);
    fs::remove(path);
}

TEST(XdfReplayCodec, TheTimelineIsExactForSaneTimesAndClosesUpWildOnes)
{
    Timeline tl;
    EXPECT_EQ(tl.offset(5'000), 0);
    EXPECT_EQ(tl.offset(7'000), 2'000);
    EXPECT_EQ(tl.offset(6'000), 1'000); // a late record: before the one it follows
    EXPECT_EQ(tl.jumps(), 0u);
    EXPECT_EQ(tl.offset(INT64_MIN), 1'000);     // the step overflows: closed up
    EXPECT_EQ(tl.offset(INT64_MAX), 1'000);     // so does this one
    EXPECT_EQ(tl.offset(INT64_MAX - 5), 995);   // a sane step from a wild stamp
    EXPECT_EQ(tl.offset(9'000), 995);           // more than a day back: closed up
    EXPECT_EQ(tl.offset(10'000), 1'995);
    EXPECT_EQ(tl.offset(10'000 + fovea::replay::kMaxStepNs), 1'995 + fovea::replay::kMaxStepNs); // a day is still a step
    EXPECT_EQ(tl.jumps(), 3u);
}

} // namespace

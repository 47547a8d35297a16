// Segment: the stream table (classic seven at 0..6, others in the table),
// the one header stamp, watching, and the refusals with their reasons. Read
// back through libfovea, which validates the layout as any 1.1 client does.
#include <gtest/gtest.h>

#include <sys/eventfd.h>
#include <unistd.h>

#include <filesystem>

#include "fovea/fovea.h"
#include "fovea_ring.h"
#include "segment.h"

using namespace fovea;

namespace {

struct Dir {
    std::string path = (std::filesystem::temp_directory_path() / ("fovea-seg-" + std::to_string(getpid()))).string();
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() { std::filesystem::remove_all(path); }
};

std::vector<StreamSpec> with_extra() {
    auto s = classic_streams();
    s.push_back({"gaze@hmd", FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), 128});
    s.push_back({"seat.state", 200, 96, 64});
    return s;
}

std::string refusal(std::vector<StreamSpec> specs) {
    Dir d;
    try {
        Segment seg(d.path, std::move(specs));
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(Segment, ClassicStreamsKeepTheirIdsNamesAndLayout) {
    Dir d;
    Segment seg(d.path, classic_streams());
    const fovea_shm_header& h = seg.header();
    EXPECT_EQ(h.version, 1u);
    EXPECT_EQ(h.minor_version, FOVEA_PROTOCOL_MINOR);
    EXPECT_EQ(h.header_size, sizeof(fovea_shm_header)); // what a 1.0 client demands
    EXPECT_EQ(h.stream_count, 7u);
    EXPECT_EQ(h.stream_total, 7u);
    EXPECT_EQ(h.stream_table_offset, 0u);
    const char* names[] = {"gaze", "gaze.filtered", "gaze.3d", "head", "events", "metrics", "status"};
    for (StreamId i = 0; i < 7; ++i) {
        EXPECT_STREQ(h.streams[i].name, names[i]);
        EXPECT_EQ(&seg.stream(i), &h.streams[i]);
        EXPECT_EQ(seg.stream(i).record_type, fovea_stream_record_type(i));
        EXPECT_EQ(seg.find(names[i]), i);
    }
    EXPECT_FALSE(seg.find("gaze@hmd"));
}

TEST(Segment, OtherStreamsLiveInTheTableWhere10ClientsDoNotLook) {
    Dir d;
    Segment seg(d.path, with_extra());
    const fovea_shm_header& h = seg.header();
    EXPECT_EQ(h.stream_count, 7u); // 1.0 clients validate and see only these
    EXPECT_EQ(h.stream_total, 9u);
    ASSERT_EQ(seg.stream_count(), 9u);
    EXPECT_EQ(seg.find("gaze@hmd"), 7u);
    EXPECT_EQ(seg.find("seat.state"), 8u);
    EXPECT_EQ(seg.spec(8).record_type, 200u);
    EXPECT_GE(h.stream_table_offset, sizeof(fovea_shm_header));
    EXPECT_EQ(reinterpret_cast<const uint8_t*>(&seg.stream(7)), seg.base() + h.stream_table_offset);
    EXPECT_EQ(fovea_check_header(&h, h.segment_size), FOVEA_OK) << fovea_last_error();
    // The inline descriptors past the classic seven stay zero.
    for (uint32_t i = 7; i < FOVEA_MAX_STREAMS; ++i) EXPECT_EQ(h.streams[i].record_size, 0u);
}

TEST(Segment, PublishStampsTypeSizeAndSeqFromTheSpec) {
    Dir d;
    Segment seg(d.path, with_extra());
    seg.mark_running();
    fovea_gaze_sample g{};
    g.h.type = 77; // whatever the producer left there
    g.h.size = 1;
    g.eye[0].x_norm = 0.25f;
    EXPECT_EQ(seg.publish(7, &g), 0u);
    EXPECT_EQ(seg.publish(7, &g), 1u);
    fovea_gaze_sample out{};
    ASSERT_EQ(fovea_ring_read(seg.base(), &seg.stream(7), 1, &out, sizeof out), FOVEA_RING_OK);
    EXPECT_EQ(out.h.type, FOVEA_REC_GAZE);
    EXPECT_EQ(out.h.size, sizeof(fovea_gaze_sample));
    EXPECT_EQ(out.h.seq, 1u);
    EXPECT_EQ(out.eye[0].x_norm, 0.25f);
    // A 1.1 client finds it by name and reads it.
    fovea_client* c = nullptr;
    ASSERT_EQ(fovea_open(&c, d.path.c_str()), FOVEA_OK) << fovea_last_error();
    uint32_t id = 0;
    ASSERT_EQ(fovea_stream_find(c, "gaze@hmd", &id), FOVEA_OK);
    EXPECT_EQ(id, 7u);
    fovea_reader* r = nullptr;
    ASSERT_EQ(fovea_reader_open(c, id, &r), FOVEA_OK);
    fovea_gaze_sample latest{};
    ASSERT_EQ(fovea_latest(r, &latest, sizeof latest), FOVEA_OK) << fovea_last_error();
    EXPECT_EQ(latest.h.seq, 1u);
    fovea_reader_close(r);
    fovea_close(c);
}

TEST(Segment, OnlyWatchedStreamsSignalTheWatcher) {
    Dir d;
    Segment seg(d.path, with_extra());
    int fd = eventfd(0, EFD_NONBLOCK);
    seg.watch(fd);
    uint8_t rec[96] = {};
    seg.publish(8, rec);
    uint64_t v = 0;
    EXPECT_LT(read(fd, &v, sizeof v), 0); // not watched: nothing
    seg.set_watched(8, true);
    seg.publish(8, rec);
    ASSERT_EQ(read(fd, &v, sizeof v), ssize_t(sizeof v));
    EXPECT_EQ(v, 1u);
    seg.set_watched(8, false);
    seg.publish(8, rec);
    EXPECT_LT(read(fd, &v, sizeof v), 0);
    seg.watch(-1);
    close(fd);
}

// The UDP publisher's wake: one write per announced sleep, however many
// records (a sample and its derived records) come before it is awake.
TEST(Segment, AWatcherIsSignalledOncePerSleep) {
    Dir d;
    Segment seg(d.path, with_extra());
    int fd = eventfd(0, EFD_NONBLOCK);
    seg.watch(fd);
    seg.set_watched(7, true);
    seg.set_watched(8, true);
    uint8_t rec[96] = {};
    uint64_t v = 0;
    seg.watcher_sleeps();
    for (int k = 0; k < 4; ++k) seg.publish(7 + k % 2, rec);
    ASSERT_EQ(read(fd, &v, sizeof v), ssize_t(sizeof v));
    EXPECT_EQ(v, 1u) << "four records, one signal";
    EXPECT_EQ(seg.watch_signals(), 1u);
    seg.watcher_woke();
    seg.publish(7, rec);
    EXPECT_LT(read(fd, &v, sizeof v), 0) << "an awake watcher finds the record when it looks";
    seg.watcher_sleeps();
    seg.publish(8, rec);
    ASSERT_EQ(read(fd, &v, sizeof v), ssize_t(sizeof v));
    EXPECT_EQ(v, 1u);
    EXPECT_EQ(seg.watch_signals(), 2u);
    seg.watch(-1);
    close(fd);
}

TEST(Segment, RefusesTablesThat10ClientsOrReadersWouldTripOver) {
    auto s = classic_streams();
    s.erase(s.begin() + 3);
    EXPECT_NE(refusal(s).find("classic"), std::string::npos);
    s = classic_streams();
    std::swap(s[0], s[1]);
    EXPECT_NE(refusal(s).find("protocol 1.0 puts \"gaze\" there"), std::string::npos);
    s = with_extra();
    s.push_back(s[7]);
    EXPECT_NE(refusal(s).find("declared twice"), std::string::npos);
    for (const char* bad : {"Gaze@hmd", "gaze@", "@hmd", "gaze hmd", "a_name_that_is_far_too_long_for_32"}) {
        s = classic_streams();
        s.push_back({bad, FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), 64});
        EXPECT_NE(refusal(s).find("stream name"), std::string::npos) << bad;
    }
    s = classic_streams();
    s.push_back({"gaze@hmd", FOVEA_REC_GAZE, 100, 64}); // shorter than a gaze sample
    EXPECT_NE(refusal(s).find("record size 100"), std::string::npos);
    s = classic_streams();
    s.push_back({"gaze@hmd", FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), 100});
    EXPECT_NE(refusal(s).find("power of two"), std::string::npos);
    EXPECT_EQ(stream_name_error("head_pose@hand-2"), "");
    // The refusal names the rule and the byte that broke it.
    EXPECT_EQ(stream_name_error("gaze@HMD"),
              "stream name \"gaze@HMD\": the device part after '@' may hold only a-z 0-9 _ . - (not 'H')");
    EXPECT_EQ(stream_name_error("Gaze@hmd"),
              "stream name \"Gaze@hmd\": the kind before '@' may hold only a-z 0-9 _ . (not 'G')");
}

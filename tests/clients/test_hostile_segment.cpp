// libfovea against a hostile segment writer (issue 11): the layout is read
// once and validated as a copy, so a descriptor changed after fovea_open
// cannot steer a reader outside the mapping; a truncated segment reads as
// gone instead of killing the reader with SIGBUS; a segment or socket that the
// runtime folder's owner did not make is refused; a daemon whose heartbeat
// stopped is reported stale. Each case runs in a child process (EXPECT_EXIT):
// before the fix they crashed.
#include <fcntl.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "fovea/fovea.h"
#include "future_producer.h"

namespace {

namespace fut = fovea::future;

struct Mapped {
    uint8_t* base = nullptr;
    size_t size = 0;
    int fd = -1;
};

class HostileSegment : public ::testing::Test {
protected:
    void SetUp() override {
        char tmpl[] = "/tmp/fovea-hostile-XXXXXX";
        ASSERT_TRUE(mkdtemp(tmpl));
        dir_ = tmpl;
        name_ = fut::write_segment(dir_);
    }
    void TearDown() override {
        fut::unlink_segment(dir_);
        rmdir(dir_.c_str());
    }
    // The segment as its (hostile) writer maps it.
    Mapped writer() {
        Mapped m;
        m.fd = shm_open(name_.c_str(), O_RDWR, 0);
        struct stat st;
        fstat(m.fd, &st);
        m.size = size_t(st.st_size);
        m.base = static_cast<uint8_t*>(mmap(nullptr, m.size, PROT_READ | PROT_WRITE, MAP_SHARED, m.fd, 0));
        return m;
    }
    fovea_stream_desc* gaze(const Mapped& m) {
        return &reinterpret_cast<fovea_shm_header*>(m.base)->streams[FOVEA_STREAM_GAZE];
    }
    std::string dir_, name_;
};

// Opens the client, lets tamper() change the segment, then reads gaze with a
// buffer fenced by canaries: exits 0 when nothing was written past the record.
template <typename F>
int read_after(const std::string& dir, F tamper) {
    fovea_client* c = nullptr;
    if (fovea_open(&c, dir.c_str()) != FOVEA_OK) return 10;
    tamper();
    fovea_reader* r = nullptr;
    if (fovea_reader_open(c, FOVEA_STREAM_GAZE, &r) != FOVEA_OK) return 0; // refused cleanly: fine too
    struct {
        fovea_gaze_sample s;
        uint8_t canary[4096];
    } buf;
    std::memset(&buf, 0x5a, sizeof buf);
    int res = fovea_latest(r, &buf.s, sizeof buf.s);
    for (uint8_t b : buf.canary)
        if (b != 0x5a) return 11; // overflow of the caller's buffer
    if (res == FOVEA_OK && buf.s.h.seq != fut::kPublished - 1) return 12; // only the untouched ring's record
    fovea_reader_close(r);
    fovea_close(c);
    return 0;
}

TEST_F(HostileSegment, RingMovedOutsideTheMappingAfterOpenIsNotFollowed) {
    EXPECT_EXIT(exit(read_after(dir_, [&] { gaze(writer())->ring_offset = uint64_t(1) << 40; })),
                ::testing::ExitedWithCode(0), "");
}

TEST_F(HostileSegment, SlotCountZeroAfterOpenIsNotUsed) {
    EXPECT_EXIT(exit(read_after(dir_, [&] {
                    Mapped m = writer();
                    gaze(m)->slot_count = 0; // mask all ones: the seq alone would pick the slot
                    __atomic_store_n(&gaze(m)->write_seq, uint64_t(1) << 40, __ATOMIC_RELEASE);
                })),
                ::testing::ExitedWithCode(0), "");
}

// (Already safe before issue 11: the reader cached its copy size at bind. Pinned.)
TEST_F(HostileSegment, LongerRecordOfUnknownTypeAfterOpenDoesNotOverflowTheBuffer) {
    EXPECT_EXIT(exit(read_after(dir_, [&] {
                    Mapped m = writer();
                    gaze(m)->record_type = 999; // unknown: a reader would copy all of record_size
                    gaze(m)->record_size = 4000;
                    gaze(m)->slot_size = 4096;
                })),
                ::testing::ExitedWithCode(0), "");
}

TEST_F(HostileSegment, StreamTableMovedAfterOpenIsNotFollowed) {
    EXPECT_EXIT(
        {
            fovea_client* c = nullptr;
            if (fovea_open(&c, dir_.c_str()) != FOVEA_OK) exit(10);
            reinterpret_cast<fovea_shm_header*>(writer().base)->stream_table_offset = uint64_t(1) << 40;
            uint32_t id = 0;
            if (fovea_stream_find(c, "seat.state", &id) != FOVEA_OK || id != fut::kSeat) exit(13);
            fovea_stream_info info{};
            info.size = sizeof info;
            exit(fovea_stream_info_get(c, id, &info) == FOVEA_OK && info.record_type == fut::kUnknownType ? 0 : 14);
        },
        ::testing::ExitedWithCode(0), "");
}

TEST_F(HostileSegment, BadLayoutsAreRefusedAtOpenWithAReason) {
    Mapped m = writer();
    fovea_stream_desc saved = *gaze(m);
    auto refused = [&](const char* what) {
        fovea_client* c = nullptr;
        int r = fovea_open(&c, dir_.c_str());
        if (c) fovea_close(c);
        *gaze(m) = saved;
        return r == FOVEA_ERR_PROTOCOL && std::strstr(fovea_last_error(), what);
    };
    gaze(m)->record_size = 0;
    EXPECT_TRUE(refused("stream 0 descriptor")) << fovea_last_error();
    gaze(m)->slot_count = 0;
    EXPECT_TRUE(refused("stream 0 descriptor")) << fovea_last_error();
    gaze(m)->slot_count = 12;
    EXPECT_TRUE(refused("slot 192 x 12")) << fovea_last_error();
    gaze(m)->ring_offset = m.size;
    EXPECT_TRUE(refused("stream 0 descriptor")) << fovea_last_error();
}

TEST_F(HostileSegment, TruncatedUnderTheReaderReadsAsGoneNotSigbus) {
    EXPECT_EXIT(
        {
            fovea_client* c = nullptr;
            fovea_reader* r = nullptr;
            if (fovea_open(&c, dir_.c_str()) != FOVEA_OK || fovea_reader_open(c, FOVEA_STREAM_GAZE, &r) != FOVEA_OK)
                exit(10);
            fovea_gaze_sample s;
            if (fovea_latest(r, &s, sizeof s) != FOVEA_OK) exit(15);
            if (ftruncate(writer().fd, 0) != 0) exit(16);
            int res = fovea_latest(r, &s, sizeof s); // the pages are gone: SIGBUS without the guard
            if (res == FOVEA_OK) exit(17);
            size_t n = 0;
            fovea_read_new(r, &s, sizeof s, &n, nullptr);
            exit(n == 0 ? 0 : 18);
        },
        ::testing::ExitedWithCode(0), "");
}

TEST_F(HostileSegment, SegmentOfAnotherUserIsRefused) {
    if (geteuid() != 0) GTEST_SKIP() << "needs root to give the segment to another uid";
    ASSERT_EQ(fchown(writer().fd, 65534, 65534), 0);
    fovea_client* c = nullptr;
    EXPECT_EQ(fovea_open(&c, dir_.c_str()), FOVEA_ERR_PROTOCOL);
    EXPECT_NE(std::strstr(fovea_last_error(), "belongs to uid 65534"), nullptr) << fovea_last_error();
}

TEST_F(HostileSegment, SegmentWritableByOthersIsRefused) {
    ASSERT_EQ(fchmod(writer().fd, 0666), 0);
    fovea_client* c = nullptr;
    EXPECT_EQ(fovea_open(&c, dir_.c_str()), FOVEA_ERR_PROTOCOL);
    EXPECT_NE(std::strstr(fovea_last_error(), "writable by others"), nullptr) << fovea_last_error();
}

TEST_F(HostileSegment, RuntimeFolderWritableByOthersIsRefused) {
    ASSERT_EQ(chmod(dir_.c_str(), 0777), 0);
    fovea_client* c = nullptr;
    EXPECT_EQ(fovea_open(&c, dir_.c_str()), FOVEA_ERR_PROTOCOL);
    EXPECT_NE(std::strstr(fovea_last_error(), "writable by others"), nullptr) << fovea_last_error();
}

TEST_F(HostileSegment, StoppedHeartbeatIsReportedStale) {
    fovea_client* c = nullptr;
    fovea_reader* r = nullptr;
    ASSERT_EQ(fovea_open(&c, dir_.c_str()), FOVEA_OK) << fovea_last_error();
    ASSERT_EQ(fovea_reader_open(c, FOVEA_STREAM_GAZE, &r), FOVEA_OK);
    // The 1.7 segment's heartbeat never moves: no daemon writes it.
    EXPECT_EQ(fovea_wait(r, 20'000), FOVEA_ERR_STALE) << fovea_last_error();
    EXPECT_NE(std::strstr(fovea_last_error(), "heartbeat has not moved"), nullptr) << fovea_last_error();
    fovea_reader_close(r);
    fovea_close(c);
}

} // namespace

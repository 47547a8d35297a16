// libfovea's read and wait calls allocate nothing in steady state, also when
// they find nothing: a game polls slow streams with timeout 0 every frame, so
// a TIMEOUT or NO_DATA return (and the restart check every 200 ms inside the
// calls) must not allocate, and fovea_last_error() must still say why. The
// counter is per thread (tests/support/alloc_count.h): the daemon is another
// process, and only this thread's allocations count. And a UDP receive takes
// a queued datagram without a poll first (this binary counts libfovea's polls).
#include <gtest/gtest.h>

#include <poll.h>

#include <string>

#include "alloc_count.h"
#include "daemon_process.h"
#include "fovea/fovea.h"
#include "foundation/clock.h"
#include "loopback_udp.h"

using namespace fovea::test;

// libfovea's poll() calls resolve to this one (the executable's symbol comes
// first), counted per thread.
namespace {
thread_local int t_polls = 0;
}
extern "C" int __poll(struct pollfd* fds, nfds_t n, int timeout);
extern "C" int poll(struct pollfd* fds, nfds_t n, int timeout) {
    ++t_polls;
    return __poll(fds, n, timeout);
}

namespace {

// An eye tracker and no head device: the head stream stays silent.
const char* kConfig = "[udp]\nport = 0\n\n[[device]]\nname = \"eyes\"\ndriver = \"synthetic\"\nrate_hz = 250\n";

// Long enough for several of the client's 200 ms restart checks.
constexpr int64_t kWindowNs = 1'200'000'000;

} // namespace

TEST(ClientHotPath, EmptyWaitsAndReadsAllocateNothingAfterTheFirst) {
    DaemonProcess d(kConfig);
    fovea_client* c = nullptr;
    ASSERT_EQ(fovea_open(&c, d.runtime().c_str()), FOVEA_OK) << fovea_last_error();
    fovea_reader* r = nullptr;
    ASSERT_EQ(fovea_reader_open(c, FOVEA_STREAM_HEAD_POSE, &r), FOVEA_OK) << fovea_last_error();
    fovea_head_pose p;
    // Warm-up: the thread's message is created and grown once (past any
    // message the loop may give: a daemon stalled by the host reads as stale).
    uint32_t id = 0;
    ASSERT_EQ(fovea_stream_by_name(c, std::string(300, 'x').c_str(), &id), FOVEA_ERR_ARGUMENT);
    ASSERT_EQ(fovea_wait(r, 0), FOVEA_ERR_TIMEOUT);
    ASSERT_EQ(fovea_latest(r, &p, sizeof p), FOVEA_ERR_NO_DATA);

    allocate_once();
    const uint64_t before = thread_allocations();
    ASSERT_EQ(before, thread_allocations()) << "reading the counter must not allocate";
    int calls = 0;
    for (const int64_t end = fovea::mono_ns() + kWindowNs; fovea::mono_ns() < end; ++calls) {
        ASSERT_EQ(fovea_wait(r, 0), FOVEA_ERR_TIMEOUT);
        ASSERT_EQ(fovea_latest(r, &p, sizeof p), FOVEA_ERR_NO_DATA);
        const int w = fovea_wait(r, 5); // sleeps: the window passes without burning a core
        ASSERT_TRUE(w == FOVEA_ERR_TIMEOUT || w == FOVEA_ERR_STALE) << fovea_result_name(w);
    }
    const uint64_t made = thread_allocations() - before;
    EXPECT_EQ(made, 0u) << "allocations in " << calls << " rounds of empty wait/latest";

    // The message is the last failure's, whole, after a longer one.
    EXPECT_EQ(fovea_wait(r, 0), FOVEA_ERR_TIMEOUT);
    EXPECT_STREQ(fovea_last_error(), "no record on head within 0 ms");
    EXPECT_EQ(fovea_stream_by_name(c, "no-such-stream-with-a-long-name", &id), FOVEA_ERR_ARGUMENT);
    EXPECT_NE(std::string(fovea_last_error()).find("no-such-stream-with-a-long-name"), std::string::npos)
        << fovea_last_error();
    EXPECT_EQ(fovea_latest(r, &p, sizeof p), FOVEA_ERR_NO_DATA);
    EXPECT_STREQ(fovea_last_error(), "stream head has no record yet");
    fovea_reader_close(r);
    fovea_close(c);
}

TEST(ClientHotPath, UdpTimeoutsAllocateNothingAfterTheFirst) {
    DaemonProcess d(kConfig);
    fovea_udp* u = subscribe_one(d.udp_port(), FOVEA_STREAM_HEAD_POSE);
    ASSERT_NE(u, nullptr) << fovea_last_error();
    alignas(8) unsigned char buf[4096];
    uint32_t sid = 0;
    size_t n = 0;
    uint64_t lost = 0;
    ASSERT_EQ(fovea_udp_recv(u, buf, sizeof buf, &sid, &n, &lost, 0), FOVEA_ERR_TIMEOUT);

    const uint64_t before = thread_allocations();
    int calls = 0;
    for (const int64_t end = fovea::mono_ns() + kWindowNs; fovea::mono_ns() < end; ++calls) {
        ASSERT_EQ(fovea_udp_recv(u, buf, sizeof buf, &sid, &n, &lost, 0), FOVEA_ERR_TIMEOUT) << fovea_last_error();
        ASSERT_EQ(fovea_udp_recv(u, buf, sizeof buf, &sid, &n, &lost, 5), FOVEA_ERR_TIMEOUT) << fovea_last_error();
    }
    EXPECT_EQ(thread_allocations() - before, 0u) << "allocations in " << calls << " rounds of empty receives";
    EXPECT_STREQ(fovea_last_error(), "no datagram within 5 ms");
    fovea_udp_close(u);
}

// Zero timeout: what is queued is taken, and neither a datagram nor its
// absence costs a poll (one system call per datagram, not two).
TEST(ClientHotPath, AZeroTimeoutReceiveTakesQueuedDatagramsWithoutPolling) {
    DaemonProcess d(kConfig);
    fovea_udp* u = subscribe_one(d.udp_port(), FOVEA_STREAM_GAZE);
    ASSERT_NE(u, nullptr) << fovea_last_error();
    fovea_gaze_sample g[4];
    uint32_t sid = 0;
    size_t n = 0;
    uint64_t lost = 0;
    int got = 0, calls = 0;
    const int polls = t_polls;
    for (const int64_t end = fovea::mono_ns() + 10'000'000'000; got < 50 && fovea::mono_ns() < end; ++calls) {
        int r = fovea_udp_recv(u, g, sizeof g, &sid, &n, &lost, 0);
        if (r == FOVEA_OK) {
            EXPECT_EQ(sid, uint32_t(FOVEA_STREAM_GAZE));
            EXPECT_EQ(n, 1u);
            ++got;
        } else {
            ASSERT_EQ(r, FOVEA_ERR_TIMEOUT) << fovea_last_error();
            fovea::sleep_for_ns(2'000'000); // the next gaze datagram is due within 4 ms
        }
    }
    EXPECT_EQ(got, 50) << "gaze datagrams from the synthetic tracker at 250 Hz";
    EXPECT_EQ(t_polls - polls, 0) << "polls in " << calls << " zero-timeout receives";
    fovea_udp_close(u);
}

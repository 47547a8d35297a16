// Clock sync (docs/sessions.md "Clock sync"): a client whose clock is offset
// and drifting against the daemon's maps daemon timestamps to its own clock
// over real UDP, within the bound it measured. Both clocks derive from this
// host's CLOCK_MONOTONIC, so the truth is known exactly.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <thread>
#include <utility>
#include <vector>

#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "fovea_os.h"
#include "scripted.h"

using namespace fovea::test;

namespace {

// local(t) = offset + t + t * ppm / 1e6, exactly (int128).
struct SkewedClock {
    int64_t offset_ns;
    int64_t ppm;
    int64_t at(int64_t mono) const { return offset_ns + mono + int64_t(__int128(mono) * ppm / 1'000'000); }
    static int64_t read(void* self) { return static_cast<SkewedClock*>(self)->at(fovea_mono_ns()); }
};

fovea::ClockSync make_sync(int port, SkewedClock* clk) {
    fovea_clock_config cfg{};
    cfg.port = uint16_t(port);
    cfg.clock = &SkewedClock::read;
    cfg.clock_ctx = clk;
    return fovea::ClockSync(cfg);
}

// What one run reported about itself: its offset, bound and reference time.
struct RunSeen {
    int64_t offset_ns, uncertainty_ns, ref_daemon_ns;
};

// The drift and its bound as docs/sessions.md defines them, from the runs'
// own reports: the line through the offsets weighted by 1/u², and
// Σ w·|t − t̄|·u / Σ w·(t − t̄)². Offsets relative to the last run: a
// CLOCK_REALTIME-sized offset would lose its nanoseconds in a double.
std::pair<double, double> drift_from(const std::vector<RunSeen>& runs) {
    const RunSeen& last = runs.back();
    double sw = 0, st = 0, so = 0;
    for (const auto& r : runs) {
        const double w = 1.0 / (double(r.uncertainty_ns) * double(r.uncertainty_ns));
        sw += w;
        st += w * double(r.ref_daemon_ns - last.ref_daemon_ns);
        so += w * double(r.offset_ns - last.offset_ns);
    }
    double stt = 0, sto = 0, worst = 0;
    for (const auto& r : runs) {
        const double w = 1.0 / (double(r.uncertainty_ns) * double(r.uncertainty_ns));
        const double dt = double(r.ref_daemon_ns - last.ref_daemon_ns) - st / sw;
        stt += w * dt * dt;
        sto += w * dt * (double(r.offset_ns - last.offset_ns) - so / sw);
        worst += w * std::fabs(dt) * double(r.uncertainty_ns);
    }
    return {sto / stt * 1e6, worst / stt * 1e6};
}

// Runs spread over ~0.7 s; after each, daemon times map to local times within the
// reported bound, and once drift is estimated it lies within its own bound.
void check_sync(SkewedClock clk) {
    DaemonProcess d(scripted_config(100));
    auto sync = make_sync(d.udp_port(), &clk);
    fovea_clock_estimate e{};
    int answered = 0;
    std::vector<RunSeen> runs;
    for (int run = 0; run < 6; ++run) {
        if (run) std::this_thread::sleep_for(std::chrono::milliseconds(120));
        e = sync.run();
        ASSERT_GE(e.answered, 1u);
        answered += int(e.answered);
        runs.push_back({e.offset_ns, e.uncertainty_ns, e.ref_daemon_ns});
        // The bound is half the round trip, widened for a client clock up to
        // 0.1 % slow over it and the daemon's time inside (under the 200 ms
        // timeout: 100 us), and no wider.
        EXPECT_GE(e.uncertainty_ns, e.rtt_ns / 2);
        EXPECT_LE(e.uncertainty_ns, int64_t(double(e.rtt_ns) * (1 + 1e-3) / 2) + 100'002)
            << "the bound is wider than the round trip it came from";
        EXPECT_LT(e.uncertainty_ns, 50'000'000) << "loopback round trip above 100 ms";
        for (int64_t t_daemon : {e.ref_daemon_ns, fovea_mono_ns(), e.ref_daemon_ns - 200'000'000}) {
            const int64_t err = sync.to_local(t_daemon) - clk.at(t_daemon);
            EXPECT_LE(std::llabs(err), sync.bound(t_daemon))
                << "run " << run << " offset " << e.offset_ns << " +- " << e.uncertainty_ns << " rtt " << e.rtt_ns;
            // And back: to_daemon inverts to_local (to within rounding).
            EXPECT_LE(std::llabs(sync.to_daemon(sync.to_local(t_daemon)) - t_daemon), 2);
        }
    }
    ASSERT_EQ(e.drift_valid, 1u);
    EXPECT_EQ(e.runs, 6u);
    // offset = daemon - local falls by ppm per unit time.
    EXPECT_LE(std::fabs(e.drift_ppm + double(clk.ppm)), e.drift_bound_ppm)
        << "drift " << e.drift_ppm << " +- " << e.drift_bound_ppm << " ppm, truth " << -clk.ppm;
    // Both follow from the runs' own reports, so neither can be inflated.
    const auto [drift, bound] = drift_from(runs);
    EXPECT_NEAR(e.drift_ppm, drift, 1e-6 * (1 + std::fabs(drift)));
    EXPECT_NEAR(e.drift_bound_ppm, bound, 1e-6 * bound);
    // Every answer the client took was counted (a reply later than its timeout is counted but not taken).
    const int replies = d.status()["udp"]["time_replies"].get<int>();
    EXPECT_GE(replies, answered);
    EXPECT_LE(replies, 6 * 8);
}

} // namespace

TEST(ClockSync, OffsetAheadDriftingFastWithinTheMeasuredBound) { check_sync({3'700'000'123, 400}); }

// A clock far behind (CLOCK_REALTIME-sized differences) that runs slow.
TEST(ClockSync, OffsetFarBehindDriftingSlowWithinTheMeasuredBound) {
    check_sync({-1'760'000'000'000'000'000, -250});
}

TEST(ClockSync, NoDaemonIsAnErrorNamingTheAddress) {
    fovea_clock_config cfg{};
    cfg.size = sizeof cfg;
    cfg.port = 9; // discard: nobody answers
    cfg.probes = 2;
    cfg.timeout_ms = 50;
    fovea_clock_sync* s = nullptr;
    ASSERT_EQ(fovea_clock_sync_open(&s, &cfg), FOVEA_OK);
    EXPECT_EQ(fovea_clock_sync_run(s, nullptr), FOVEA_ERR_NO_DAEMON);
    EXPECT_NE(std::string(fovea_last_error()).find("127.0.0.1:9"), std::string::npos) << fovea_last_error();
    fovea_clock_estimate e{};
    e.size = sizeof e;
    EXPECT_EQ(fovea_clock_sync_estimate(s, &e), FOVEA_ERR_NO_DATA);
    fovea_clock_sync_close(s);
}

// Malformed requests get an error reply (when at least as long as it) and a
// count; the daemon keeps answering.
TEST(ClockSync, MalformedRequestsAreRefusedAndCounted) {
    DaemonProcess d(scripted_config(100));
    const int port = d.udp_port();
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    struct {
        fovea_dgram_header h;
        fovea_time_body b;
    } m{};
    m.h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_TIME_REQUEST);
    // Shorter than the 56-byte error: counted, never answered (no reply outgrows its request).
    ASSERT_EQ(send(fd, &m, sizeof m.h + 8, 0), ssize_t(sizeof m.h + 8));
    m.h = fovea_dgram_header_make(FOVEA_DGRAM_TIME_REQUEST); // 1.0 header: the kind is 1.1's
    ASSERT_EQ(send(fd, &m, sizeof m, 0), ssize_t(sizeof m));
    m.h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_TIME_REQUEST);
    ASSERT_EQ(send(fd, &m, sizeof m.h + 16, 0), ssize_t(sizeof m.h + 16)); // body too short
    for (int k = 0; k < 2; ++k) { // the daemon answers in order: these are the last two's
        pollfd p{fd, POLLIN, 0};
        ASSERT_EQ(poll(&p, 1, 2000), 1);
        alignas(8) uint8_t buf[FOVEA_DGRAM_MAX];
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        fovea_dgram_header h;
        const void* body;
        size_t len;
        ASSERT_EQ(fovea_decode_datagram(buf, size_t(n), &h, &body, &len), FOVEA_OK) << fovea_last_error();
        EXPECT_EQ(h.kind, FOVEA_DGRAM_ERROR);
    }
    close(fd);
    EXPECT_EQ(d.status()["udp"]["bad_datagrams"].get<int>(), 3);
    SkewedClock clk{0, 0};
    auto sync = make_sync(port, &clk);
    auto e = sync.run();
    EXPECT_LE(std::llabs(e.offset_ns), e.uncertainty_ns);
}

// Daemon level: a real fovead owns ISCAN + Flock (ptys) or SMI (UDP) played
// by the emulators, and a shared-memory client reads what it publishes. A
// Flock disconnect is marked lost and recovers without a restart while the
// ISCAN gaze stream is not disturbed. A device log replays through fovead
// (fovea-sim replay as its own process) to exactly the .chk's samples.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <fstream>

#include "daemon_process.h"
#include "e2e_util.h"
#include "fob_emulator.h"
#include "fovea/fovea.hpp"
#include "iscan_emulator.h"
#include "smi_emulator.h"

using namespace fovea;
using namespace fovea::test;

namespace {

std::string device_state(DaemonProcess& d, const std::string& name) {
    auto st = d.status();
    for (auto& dev : st["devices"])
        if (dev["name"] == name) return dev["state"];
    if (std::getenv("FOVEA_TEST_DEBUG")) std::fprintf(stderr, "%s\n", st.dump().substr(0, 600).c_str());
    return "?";
}

// The eye source's two timing histograms, taken when no sample is in
// flight: one entry per published raw sample each, and a sample is in the
// ring before its wakes and the graph, so every quantile of read -> visible
// is at most that of read -> published.
void expect_visible_before_published(DaemonProcess& d, const std::string& name, size_t samples) {
    auto st = d.status();
    for (auto& dev : st["devices"]) {
        if (dev["name"] != name) continue;
        auto quantile = [](const nlohmann::json& h, double q) {
            double total = 0, acc = 0;
            for (auto& b : h) total += b[1].get<double>();
            for (auto& b : h)
                if ((acc += b[1].get<double>()) >= q * total) return b[0].get<double>();
            return -1.0;
        };
        double n_vis = 0, n_pub = 0;
        for (auto& b : dev["visible_hist"]) n_vis += b[1].get<double>();
        for (auto& b : dev["pipeline_hist"]) n_pub += b[1].get<double>();
        EXPECT_EQ(n_vis, double(samples)) << "one visible stamp per published raw sample";
        EXPECT_EQ(n_pub, double(samples));
        for (double q : {0.5, 0.9, 0.99})
            EXPECT_LE(quantile(dev["visible_hist"], q), quantile(dev["pipeline_hist"], q)) << "quantile " << q;
        return;
    }
    ADD_FAILURE() << "no device " << name << " in the status";
}

template <typename R>
std::vector<R> drain(fovea::Reader<R>& r, std::vector<R>& acc, uint64_t* lost = nullptr) {
    std::vector<R> buf(4096);
    uint64_t l = 0;
    for (auto& x : r.read_new(buf, &l)) acc.push_back(x);
    if (lost) *lost += l; // overwritten before this reader came back: the reader's loss, not fovead's
    return acc;
}

// fovead owning an ISCAN (binocular POR + pupil words) and a Flock on two ptys.
std::string iscan_and_flock(const std::string& iscan_link, const std::string& fob_link) {
    return fmt::format(R"([udp]
port = 0

[[device]]
name = "eyes"
driver = "iscan"
path = "{}"
rate_hz = 240
timeout_ms = 300
pupil_scale = 0.1
words = ["por_h", "por_v", "pupil_d", "por_h2", "por_v2", "pupil_d2"]

[[device]]
name = "head"
driver = "fob"
path = "{}"
baud = 115200
boot_ms = 0
rts_ms = 0
timeout_ms = 300
)",
                       iscan_link, fob_link);
}

// An SMI emulator on two free UDP ports and a fovead that owns it (name "smi").
struct SmiRig {
    uint16_t cmd = sim::free_udp_port(), data = sim::free_udp_port();
    sim::SmiEmulator emu{options(cmd, data)};
    bool started = (emu.start(), true); // binds the emulator's sockets before its thread runs
    Background player{[this](std::atomic<bool>& s) { emu.run(s); }};
    DaemonProcess daemon{fmt::format("[udp]\nport = 0\n\n[[device]]\nname = \"smi\"\ndriver = \"smi\"\n"
                                     "command_port = {}\ndata_port = {}\nformat = \"%ET %TU %SX %SY %PD\"\n",
                                     cmd, data)};

    static sim::SmiEmuOptions options(uint16_t cmd, uint16_t data) {
        sim::SmiEmuOptions o;
        o.command_port = cmd;
        o.data_port = data;
        o.rate_hz = 250;
        return o;
    }
};

} // namespace

TEST(DaemonDevices, IscanAndFlockStreamAndAFlockDisconnectLeavesGazeAlone) {
    std::string il = unique_path("d-iscan"), fl = unique_path("d-fob");
    sim::IscanEmuOptions io;
    io.serial.link = il;
    io.serial.rate_hz = 240;
    io.serial.truth_path = il + ".truth";
    sim::IscanEmulator ie(io);
    ie.start();
    sim::FobEmuOptions fo;
    fo.serial.link = fl;
    fo.serial.baud = 115200;
    fo.serial.rate_hz = 100;
    fo.serial.faults.disconnect_at_s = 1.0;
    fo.serial.faults.reconnect_ms = 600;
    sim::FobEmulator fe(fo);
    fe.start();
    Background bi([&](std::atomic<bool>& s) { ie.run(s); });
    Background bf([&](std::atomic<bool>& s) { fe.run(s); });
    DaemonProcess d(iscan_and_flock(il, fl));
    fovea::Client c(d.runtime());
    auto gr = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
    auto hr = c.reader<fovea_head_pose>(FOVEA_STREAM_HEAD_POSE);
    std::vector<fovea_gaze_sample> gaze;
    std::vector<fovea_head_pose> head;
    bool saw_lost = false;
    uint64_t gaze_lost = 0; // records this test's reader was too late for (a stalled host)
    int64_t end = mono_ns() + 2'600'000'000;
    while (mono_ns() < end) {
        drain(gr, gaze, &gaze_lost);
        drain(hr, head);
        std::string st = device_state(d, "head");
        if (std::getenv("FOVEA_TEST_DEBUG")) std::fprintf(stderr, "%s ", st.c_str());
        saw_lost = saw_lost || st == "lost";
        sleep_ms(20);
    }
    EXPECT_TRUE(saw_lost) << "the Flock's hang-up must show as lost";
    EXPECT_TRUE(eventually([&] { return device_state(d, "head") == "streaming"; }, std::chrono::seconds(3)))
        << "the Flock must come back without a daemon restart";
    drain(hr, head);
    ASSERT_GT(gaze.size(), 400u);
    ASSERT_GT(head.size(), 50u);
    // The Flock's outage: the longest gap between head poses (fovead's own
    // stamps, on both sides of it).
    int64_t gap_from = 0, gap_to = 0;
    for (size_t i = 1; i < head.size(); ++i)
        if (head[i].h.t_host_ns - head[i - 1].h.t_host_ns > gap_to - gap_from)
            gap_from = head[i - 1].h.t_host_ns, gap_to = head[i].h.t_host_ns;
    EXPECT_GT(gap_to - gap_from, 500'000'000) << "head poses on both sides of the outage";
    // Gaze went on inside it: what the ISCAN emulator wrote during the outage
    // (truth t_ns, the same CLOCK_MONOTONIC) fovead published during it, not
    // after the Flock came back. Compared count to count, not as a latency: a
    // host stall freezes emulator and both device threads alike, while a gaze
    // thread held by the Flock's reconnect publishes none of them in time.
    // Records written in the outage's last 100 ms may be read after it.
    auto truth = read_jsonl(io.serial.truth_path);
    size_t written = 0, published = 0;
    for (auto& t : truth) {
        const int64_t at = t["t_ns"].get<int64_t>();
        written += at > gap_from && at < gap_to - 100'000'000;
    }
    // Counted by fovead's seq, so records this reader missed still count.
    uint64_t first_in = UINT64_MAX, last_in = 0;
    for (auto& g : gaze)
        if (g.h.t_host_ns > gap_from && g.h.t_host_ns < gap_to)
            first_in = std::min(first_in, g.h.seq), last_in = std::max(last_in, g.h.seq);
    if (first_in <= last_in) published = size_t(last_in - first_in + 1);
    EXPECT_GT(written, 60u) << "the outage spans a few hundred ISCAN records";
    EXPECT_GE(published, written * 9 / 10) << "the ISCAN stream paused while the Flock was gone";
    // Published gaze equals the emulator's truth (both eyes, quantised to
    // whole px), each record once, and none skipped while the client read
    // but what fovead's open may cut at the start of a stream already
    // running (as the emulator test allows: 2).
    auto m = match_iscan_truth(gaze, truth);
    EXPECT_EQ(m.unmatched, "") << "a published sample matches no truth record";
    EXPECT_EQ(m.matched, gaze.size());
    EXPECT_LE(m.last + 1 - m.first - m.matched, 2u + gaze_lost)
        << "clean stream: truth records between the first and last read were lost, the first: "
        << (m.first_skipped < truth.size() ? truth[m.first_skipped].dump() : "none");
    unlink(io.serial.truth_path.c_str());
}

TEST(DaemonDevices, SmiThroughFoveadKeepsDeviceTime) {
    SmiRig rig;
    DaemonProcess& d = rig.daemon;
    fovea::Client c(d.runtime());
    auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
    std::vector<fovea_gaze_sample> g;
    ASSERT_TRUE(eventually([&] { return drain(r, g).size() > 100; }, std::chrono::seconds(5)));
    for (auto& s : g) {
        EXPECT_NE(s.h.t_device_ns, FOVEA_TIME_NONE);
        EXPECT_TRUE((s.eye[0].valid & FOVEA_EYE_GAZE) || s.eye[0].valid == FOVEA_EYE_BLINK);
    }
}

TEST(DaemonDevices, DeviceLogReplaysThroughFoveadToTheChk) {
    const std::string dir = std::string(FOVEA_SOURCE_DIR) + "/tests/data/devices/";
    std::string link = unique_path("d-replay");
    TempDir t;
    std::string out = t.path + "/replay.out";
    // The replay waits for the host's start byte, so fovead may start second.
    pid_t rp = spawn({bin("fovea-sim"), "replay", dir + "iscan-clean.log", "--link", link, "--sync-timeout-ms", "10000"}, out);
    ASSERT_TRUE(eventually([&] { return access(link.c_str(), F_OK) == 0; }, std::chrono::seconds(5)));
    DaemonProcess d(fmt::format("[udp]\nport = 0\n\n[[device]]\nname = \"eyes\"\ndriver = \"iscan\"\npath = \"{}\"\n"
                                "rate_hz = 240\ntimeout_ms = 300\npupil_scale = 0.1\n"
                                "words = [\"por_h\", \"por_v\", \"pupil_d\", \"por_h2\", \"por_v2\", \"pupil_d2\"]\n",
                                link));
    fovea::Client c(d.runtime());
    auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
    std::vector<std::string> want;
    std::ifstream chk(dir + "iscan-clean.chk");
    for (std::string l; std::getline(chk, l);)
        if (l.find("\"gaze\"") != std::string::npos) want.push_back(l);
    std::vector<fovea_gaze_sample> g;
    int st = 0;
    int64_t end = mono_ns() + 15'000'000'000;
    while (mono_ns() < end && waitpid(rp, &st, WNOHANG) == 0) {
        drain(r, g);
        sleep_ms(20);
    }
    // The replayer has written the whole log; fovead may still be reading
    // the pty: wait until it has published every record the .chk holds.
    auto published = [&] { return c.header().streams[FOVEA_STREAM_GAZE].write_seq; };
    EXPECT_TRUE(eventually([&] { return published() >= want.size(); }, std::chrono::seconds(10)))
        << "fovead published " << published() << " of the log's " << want.size() << " samples";
    drain(r, g);
    kill(rp, SIGTERM);
    waitpid(rp, &st, 0);
    // The client attaches once fovead answers; records published before that
    // are not read. What it read must be exactly the .chk's last records.
    ASSERT_LE(g.size(), want.size());
    size_t off = want.size() - g.size();
    EXPECT_LE(off, want.size() / 2) << "the client attached late";
    for (size_t i = 0; i < g.size(); ++i) ASSERT_EQ(sim::gaze_json(g[i]), want[off + i]) << "sample " << i;
    expect_visible_before_published(d, "eyes", want.size()); // the log has ended: nothing in flight
}

TEST(DaemonDevices, SmiCalibrationPassesThroughTheControlSocket) {
    // The SMI calibrates itself: fovead forwards its dialogue both ways.
    SmiRig rig;
    DaemonProcess& d = rig.daemon;
    ASSERT_TRUE(eventually([&] { return device_state(d, "smi") == "streaming"; }, std::chrono::seconds(5)));
    EXPECT_EQ(d.request({{"cmd", "device"}, {"name", "smi"}, {"send", "ET_CAL 9"}})["ok"], true);
    std::vector<std::string> got;
    ASSERT_TRUE(eventually([&] {
        auto reply = d.request({{"cmd", "device"}, {"name", "smi"}, {"receive", true}}); // named: see DaemonProcess
        for (auto& m : reply["messages"]) got.push_back(m);
        size_t points = 0;
        for (auto& m : got) points += m.rfind("ET_PNT", 0) == 0;
        return points >= 9;
    }, std::chrono::seconds(5)));
    EXPECT_EQ(got.front().rfind("ET_CAL 9", 0), 0u) << got.front();
    // Refusals name what was wrong.
    auto r = d.request({{"cmd", "device"}, {"name", "nope"}, {"send", "ET_CAL 9"}});
    EXPECT_NE(r["error"].get<std::string>().find("no device named"), std::string::npos);
    r = d.request({{"cmd", "device"}, {"name", "smi"}, {"send", "ET_CAL 9\nET_STP"}});
    EXPECT_NE(r["error"].get<std::string>().find("one line"), std::string::npos);
}

TEST(DaemonDevices, WorldGazeCombinesTheIscanRaysWithTheFlockPose) {
    // gaze.3d reads the head stream as a side input: with a Flock streaming,
    // the vergence point is also placed in the world through the head pose.
    std::string il = unique_path("w-iscan"), fl = unique_path("w-fob");
    sim::IscanEmuOptions io;
    io.serial.link = il;
    io.serial.rate_hz = 240;
    sim::IscanEmulator ie(io);
    ie.start();
    sim::FobEmuOptions fo;
    fo.serial.link = fl;
    fo.serial.baud = 115200;
    fo.serial.rate_hz = 100;
    sim::FobEmulator fe(fo);
    fe.start();
    Background bi([&](std::atomic<bool>& s) { ie.run(s); });
    Background bf([&](std::atomic<bool>& s) { fe.run(s); });
    DaemonProcess d(iscan_and_flock(il, fl));
    ASSERT_TRUE(eventually([&] { return device_state(d, "head") == "streaming" && device_state(d, "eyes") == "streaming"; },
                           std::chrono::seconds(5)));
    fovea::Client c(d.runtime());
    c.subscribe(FOVEA_STREAM_GAZE_3D);
    auto r = c.reader<fovea_gaze3d>(FOVEA_STREAM_GAZE_3D);
    auto hr = c.reader<fovea_head_pose>(FOVEA_STREAM_HEAD_POSE);
    std::vector<fovea_gaze3d> g3;
    ASSERT_TRUE(eventually([&] { return drain(r, g3).size() > 200; }, std::chrono::seconds(5)));
    auto pose = hr.latest();
    ASSERT_TRUE(pose.has_value());
    size_t world = 0;
    for (auto& x : g3) {
        for (float v : x.point) ASSERT_TRUE(std::isfinite(v));
        if (!(x.h.flags & FOVEA_G3D_WORLD)) continue;
        ++world;
        for (float v : x.point_world) ASSERT_TRUE(std::isfinite(v));
    }
    EXPECT_GT(world, g3.size() * 9 / 10) << "the head pose was not applied";
    // The world point is the head-frame point moved by the head pose: it is
    // as far from the head position as the point is from the eyes.
    const auto& last = g3.back();
    const double d_head = std::hypot(last.point[0], last.point[1], last.point[2]);
    const double d_world = std::hypot(last.point_world[0] - pose->position_m[0], last.point_world[1] - pose->position_m[1],
                                      last.point_world[2] - pose->position_m[2]);
    EXPECT_NEAR(d_world, d_head, 0.05 + 0.1 * d_head);
}

// The motion seat end to end: client -> fovead's envelope, lease and
// watchdog -> the synthetic seat's plant (its measured attitude is the
// truth) -> seat.state in shared memory. Hostile input included: targets
// outside the envelope, non-finite and rapidly alternating ones, two
// clients fighting over the lease, a controller that falls silent or is
// killed, SIGTERM; each gets a clear answer, the seat stays inside its
// envelope and the eye stream beside it keeps flowing.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <cmath>
#include <limits>
#include <thread>

#include <fmt/format.h>

#include "command_client.h"
#include "daemon_process.h"
#include "fovea/fovea.hpp"
#include "fovea_seat.h"
#include "segment_view.h"

using namespace fovea::test;
using namespace std::chrono_literals;

namespace {

const char* kConfig = R"([udp]
enabled = false

[[device]]
name = "eye"
driver = "synthetic"
rate_hz = 250

[[device]]
name = "chair"
driver = "synthetic_actuator"
kind = "seat"
rate_hz = 250

[device.seat]
pitch_max_deg = 20
roll_max_deg = 15
pitch_rate_dps = 40
roll_rate_dps = 40
pitch_accel_dps2 = 200
roll_accel_dps2 = 200
watchdog_ms = 100

[[device]]
name = "bench"
driver = "synthetic_actuator"
kind = "seat"
rate_hz = 100
)";

constexpr double kPitchMax = 20, kRollMax = 15, kRate = 40;

struct Rig {
    DaemonProcess d{kConfig};
    bool up = eventually([this] {
        auto st = d.status();
        for (auto& dev : st["devices"])
            if (dev["state"] != "streaming" || (dev.contains("seat") && dev["seat"]["shaping"] != true)) return false;
        return true;
    });
    SegmentView v{d.runtime()};
    uint32_t state = *v.find("seat.state");
    uint32_t gaze = *v.find("gaze");
    bool has_state = eventually([this] { return v.write_seq(state) > 0; });

    fovea_seat_state latest() const { return v.latest<fovea_seat_state>(state).value(); }
    template <typename P>
    bool wait(P pred, std::chrono::milliseconds t = 4s) {
        return eventually([&] { return pred(latest()); }, t);
    }
    // Every record since from is inside the envelope (measured and commanded).
    void expect_inside(uint64_t from) const {
        for (const auto& s : v.read_from<fovea_seat_state>(state, from)) {
            ASSERT_LE(std::fabs(s.cmd_pitch_deg), kPitchMax + 1e-4) << "seq " << s.h.seq;
            ASSERT_LE(std::fabs(s.cmd_roll_deg), kRollMax + 1e-4);
            ASSERT_LE(std::fabs(s.pitch_deg), kPitchMax + 1e-4);
            ASSERT_LE(std::fabs(s.roll_deg), kRollMax + 1e-4);
            ASSERT_LE(std::fabs(s.cmd_pitch_rate_dps), kRate + 1e-3);
        }
    }
};

bool near(double a, double b, double tol = 0.05) { return std::fabs(a - b) <= tol; }

// Keeps the lease of c until pred() holds (or 6 s pass): a loaded machine may run late.
template <typename P>
bool keep_until(fovea::Commander& c, P pred) {
    auto end = std::chrono::steady_clock::now() + 6s;
    while (std::chrono::steady_clock::now() < end) {
        c.acquire("chair");
        if (pred()) return true;
        std::this_thread::sleep_for(20ms);
    }
    return pred();
}

} // namespace

TEST(Seat, StreamsAreNamedByPrimarityAndCarryTheSeatState) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    EXPECT_TRUE(r.v.find("seat.state@bench")) << "the second seat is seat.state@DEVICE";
    EXPECT_FALSE(r.v.find("seat.state@chair"));
    auto s = r.latest();
    EXPECT_EQ(s.h.type, FOVEA_REC_SEAT_STATE);
    EXPECT_EQ(s.h.size, sizeof(fovea_seat_state));
    EXPECT_EQ(s.flags & (FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED), FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED);
    EXPECT_FALSE(s.flags & FOVEA_SEAT_CONTROLLED);
    auto devs = r.d.request({{"cmd", "devices"}})["devices"];
    ASSERT_EQ(devs[1]["name"], "chair");
    EXPECT_EQ(devs[1]["seat"]["envelope"]["pitch"]["max_deg"], 20);
    EXPECT_EQ(devs[1]["seat"]["watchdog_ms"], 100);
    EXPECT_EQ(devs[2]["seat"]["envelope"]["pitch"]["max_deg"], 20) << "the default envelope is +-20 deg";
}

// libfovea's UDP subscriber skips record types it does not know; seat.state
// must be one it knows, whole records of the seat's own bytes.
TEST(Seat, SeatStateReachesALibfoveaUdpSubscriber) {
    DaemonProcess d("[udp]\nport = 0\n\n[[device]]\nname = \"chair\"\ndriver = \"synthetic_actuator\"\n"
                    "kind = \"seat\"\nrate_hz = 100\n");
    SegmentView v{d.runtime()};
    auto id = v.find("seat.state");
    ASSERT_TRUE(id);
    ASSERT_TRUE(eventually([&] { return v.write_seq(*id) > 0; }));
    fovea_udp_config cfg{};
    cfg.port = uint16_t(d.udp_port());
    cfg.lease_ms = 2000;
    fovea::UdpSubscriber u(cfg, {*id});
    std::optional<fovea::UdpSubscriber::Batch> b;
    for (int i = 0; i < 20 && !b; ++i) b = u.recv(200ms);
    ASSERT_TRUE(b) << "no seat.state datagram in 4 s";
    EXPECT_EQ(b->stream, *id);
    ASSERT_GE(b->count, 1u);
    const fovea_seat_state s = b->as<fovea_seat_state>()[0];
    EXPECT_EQ(s.h.type, FOVEA_REC_SEAT_STATE);
    EXPECT_EQ(s.h.size, sizeof(fovea_seat_state));
    EXPECT_EQ(s.flags & (FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED), FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED);
}

TEST(Seat, MoveIsShapedInsideTheEnvelopeAndClampedTargetsSaySo) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    const uint64_t from = r.v.write_seq(r.state);
    fovea::Commander c(r.d.runtime());
    auto rep = c.move("chair", 12, -6);
    ASSERT_EQ(rep.status, FOVEA_CMD_ACCEPTED) << rep.reason;
    const uint64_t seq = rep.command_seq;
    EXPECT_TRUE(keep_until(c, [&] {
        auto s = r.latest();
        return s.command_seq >= seq && near(s.pitch_deg, 12) && near(s.roll_deg, -6);
    }));
    auto s = r.latest();
    EXPECT_TRUE(s.flags & FOVEA_SEAT_CONTROLLED);
    EXPECT_FALSE(s.flags & FOVEA_SEAT_LIMIT);
    // 12 deg at 40 deg/s takes at least 0.3 s: the shaper, not the plant, paced it.
    auto recs = r.v.read_from<fovea_seat_state>(r.state, from);
    int64_t t_start = 0, t_end = 0;
    for (auto& x : recs) {
        if (!t_start && x.cmd_pitch_deg > 0.01) t_start = x.h.t_host_ns;
        if (!t_end && x.cmd_pitch_deg > 11.9) t_end = x.h.t_host_ns;
    }
    ASSERT_TRUE(t_start && t_end);
    EXPECT_GE(double(t_end - t_start) * 1e-9, 11.9 / kRate - 0.02);
    r.expect_inside(from);

    ASSERT_EQ(c.acquire("chair").status, FOVEA_CMD_ACCEPTED); // renew: the checks above took time
    auto cl = c.move("chair", 45, 0);
    EXPECT_EQ(cl.status, FOVEA_CMD_CLAMPED);
    EXPECT_NE(std::string(cl.reason).find("pitch 45 -> 20"), std::string::npos) << cl.reason;
    EXPECT_DOUBLE_EQ(cl.applied[0], 20);
    EXPECT_TRUE(r.wait([&](const fovea_seat_state& st) { return (st.flags & FOVEA_SEAT_LIMIT) != 0; }, 1s));
    c.release("chair");
}

TEST(Seat, GarbageTargetsAreRefusedAndChangeNothing) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    CommandSocket raw(r.d.runtime());
    const double inf = std::numeric_limits<double>::infinity();
    struct Case {
        fovea_command c;
        const char* says;
    } cases[] = {
        {CommandSocket::make("chair", FOVEA_CMD_SET_TARGET, {std::nan(""), 0}), "not a finite"},
        {CommandSocket::make("chair", FOVEA_CMD_SET_TARGET, {0, inf}), "not a finite"},
        {CommandSocket::make("chair", FOVEA_CMD_SET_TARGET, {1}), "needs 2 values"},
        {CommandSocket::make("chair", FOVEA_CMD_BURST, {5, 5, -1, 0}), "peak_accel"},
        {CommandSocket::make("chair", FOVEA_CMD_BURST, {5, 5, 0, 1e9}), "duration"},
        {CommandSocket::make("chair", FOVEA_CMD_CUE, {1e6, 0, 9.8, 0, 0, 0}), "specific force"},
        {CommandSocket::make("chair", FOVEA_CMD_CUE, {0, 0, 9.8, std::nan(""), 0, 0}), "angular velocity"},
        {CommandSocket::make("chair", 99), "unknown op"},
        {CommandSocket::make("eye", FOVEA_CMD_ACQUIRE), "not an actuator"},
    };
    const auto before = r.latest();
    const uint64_t gaze0 = r.v.write_seq(r.gaze);
    for (auto& k : cases) {
        auto rep = raw.send_cmd(k.c);
        EXPECT_EQ(rep.status, FOVEA_CMD_REFUSED) << k.says;
        EXPECT_NE(std::string(rep.reason).find(k.says), std::string::npos) << rep.reason;
    }
    std::this_thread::sleep_for(150ms);
    const auto after = r.latest();
    EXPECT_EQ(after.command_seq, before.command_seq);
    EXPECT_FLOAT_EQ(after.pitch_deg, before.pitch_deg) << "nothing moved";
    EXPECT_FALSE(after.flags & FOVEA_SEAT_CONTROLLED) << "a refused command takes no lease";
    EXPECT_GT(r.v.write_seq(r.gaze), gaze0 + 10) << "the eye stream kept flowing";
    // The JSON path refuses the same way.
    auto j = r.d.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "burst"}, {"target", {1, "x"}}});
    EXPECT_EQ(j["ok"], false);
    EXPECT_NE(j["error"].get<std::string>().find("not a number"), std::string::npos) << j.dump();
}

TEST(Seat, RapidlyAlternatingTargetsStayInsideTheEnvelope) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    const uint64_t from = r.v.write_seq(r.state);
    const uint64_t gaze0 = r.v.write_seq(r.gaze);
    fovea::Commander c(r.d.runtime());
    for (int k = 0; k < 600; ++k) { // +-full scale (and beyond) as fast as the socket takes it
        const double s = (k & 1) ? 1 : -1;
        auto rep = c.move("chair", s * 90, -s * 90);
        ASSERT_NE(rep.status, FOVEA_CMD_REFUSED) << rep.reason; // targets supersede: no queue to fill
    }
    std::this_thread::sleep_for(100ms);
    r.expect_inside(from);
    EXPECT_GT(r.v.write_seq(r.gaze), gaze0 + 10);
}

TEST(Seat, OneControllerAtATimeStopIsForEveryOperator) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    auto a = std::make_unique<fovea::Commander>(r.d.runtime());
    fovea::Commander b(r.d.runtime());
    ASSERT_EQ(a->acquire("chair").status, FOVEA_CMD_ACCEPTED);
    auto busy = b.acquire("chair");
    EXPECT_EQ(busy.status, FOVEA_CMD_REFUSED);
    EXPECT_EQ(busy.error, FOVEA_CMD_EBUSY);
    EXPECT_NE(std::string(busy.reason).find("controlled by another connection (uid"), std::string::npos) << busy.reason;
    EXPECT_EQ(b.move("chair", 5, 5).error, FOVEA_CMD_EBUSY);
    EXPECT_EQ(b.neutral("chair").error, FOVEA_CMD_EBUSY);
    EXPECT_EQ(b.release("chair").error, FOVEA_CMD_EBUSY);
    EXPECT_EQ(b.stop("chair").status, FOVEA_CMD_ACCEPTED) << "an emergency stop needs no lease";
    // A moves; its connection closes; the seat returns to neutral and B may take it.
    ASSERT_EQ(a->move("chair", 10, 0).status, FOVEA_CMD_ACCEPTED);
    ASSERT_TRUE(keep_until(*a, [&] { return r.latest().pitch_deg > 5; }));
    a.reset();
    EXPECT_TRUE(r.wait([](const fovea_seat_state& s) { return (s.flags & FOVEA_SEAT_WATCHDOG) != 0; }, 1s));
    EXPECT_TRUE(r.wait([](const fovea_seat_state& s) { return near(s.pitch_deg, 0, 1e-3) && !(s.flags & FOVEA_SEAT_CONTROLLED); }));
    EXPECT_EQ(b.acquire("chair").status, FOVEA_CMD_ACCEPTED);
    EXPECT_TRUE(r.wait([](const fovea_seat_state& s) { return !(s.flags & FOVEA_SEAT_WATCHDOG); }, 1s));
}

TEST(Seat, ASilentControllerLosesTheSeatToNeutral) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    fovea::Commander c(r.d.runtime());
    ASSERT_EQ(c.move("chair", 15, -10).status, FOVEA_CMD_ACCEPTED);
    keep_until(c, [&] { return near(r.latest().pitch_deg, 15) && near(r.latest().roll_deg, -10); });
    auto held = r.latest();
    ASSERT_TRUE(near(held.pitch_deg, 15)) << held.pitch_deg;
    // A host stall during the keep-alive may have tripped the watchdog already: count from here.
    const int trips = r.d.request({{"cmd", "devices"}})["devices"][1]["seat"]["watchdog_trips"].get<int>();
    const uint64_t from = r.v.write_seq(r.state);
    // Silence, connection still open: past watchdog_ms the seat heads home.
    EXPECT_TRUE(r.wait([](const fovea_seat_state& s) { return near(s.pitch_deg, 0, 1e-3) && near(s.roll_deg, 0, 1e-3); }));
    auto recs = r.v.read_from<fovea_seat_state>(r.state, from);
    ASSERT_FALSE(recs.empty());
    EXPECT_TRUE(recs.back().flags & FOVEA_SEAT_WATCHDOG);
    EXPECT_FALSE(recs.back().flags & FOVEA_SEAT_CONTROLLED);
    r.expect_inside(from);
    auto devs = r.d.request({{"cmd", "devices"}})["devices"];
    EXPECT_EQ(devs[1]["seat"]["watchdog_trips"], trips + 1) << "the silence trips the watchdog once";
    EXPECT_EQ(devs[1]["seat"]["controller"], "");
    // The silent client's next command finds a free seat again.
    EXPECT_EQ(c.acquire("chair").status, FOVEA_CMD_ACCEPTED);
}

TEST(Seat, BurstAndCueThroughJson) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    Control ctl(r.d.runtime());
    auto b = ctl.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "burst"}, {"target", {10, 5}},
                          {"duration", 0.8}});
    ASSERT_EQ(b["ok"], true) << b.dump();
    EXPECT_EQ(b["status"], "accepted");
    EXPECT_DOUBLE_EQ(b["applied"][2].get<double>(), 0.8);
    auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < 6s) { // keepalive until there (a loaded machine runs late)
        ctl.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "acquire"}});
        if (near(r.latest().pitch_deg, 10) && near(r.latest().roll_deg, 5)) break;
        std::this_thread::sleep_for(20ms);
    }
    auto s = r.latest();
    EXPECT_TRUE(near(s.pitch_deg, 10) && near(s.roll_deg, 5)) << s.pitch_deg << " " << s.roll_deg;
    auto fast = ctl.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "burst"}, {"target", {-10, 0}},
                             {"duration", 0.05}});
    EXPECT_EQ(fast["status"], "clamped") << fast.dump();
    EXPECT_NE(fast["reason"].get<std::string>().find("lengthened"), std::string::npos);
    // Cueing from rest at neutral: a sustained forward acceleration tilts the
    // seat nose up, at the tilt-rate limit (a cue stream that starts away from
    // the washout's attitude gets there at the envelope's rate instead).
    t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < 6s) {
        ctl.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "neutral"}});
        auto st = r.latest();
        if (near(st.cmd_pitch_deg, 0, 1e-6) && near(st.cmd_roll_deg, 0, 1e-6) && st.cmd_pitch_rate_dps == 0) break;
        std::this_thread::sleep_for(20ms);
    }
    t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < 1500ms) {
        auto c = ctl.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "cue"},
                              {"specific_force", {3.0, 0, 9.8}}, {"angular_velocity", {0, 0, 0}}});
        ASSERT_EQ(c["ok"], true) << c.dump();
        std::this_thread::sleep_for(20ms);
    }
    EXPECT_GT(r.latest().cmd_pitch_rate_dps, 0.5) << "tilting nose up at the tilt-rate limit";
    EXPECT_LE(r.latest().cmd_pitch_rate_dps, 3.0 + 1e-3);
    // A tiny peak acceleration is shortened to the 60 s a burst may take, and
    // the answer says so (before: accepted as a burst of about 10^6 s).
    auto gentle = ctl.request({{"cmd", "actuator"}, {"device", "chair"}, {"op", "burst"}, {"target", {5, 0}},
                               {"peak_accel", 1e-12}});
    EXPECT_EQ(gentle["status"], "clamped") << gentle.dump();
    EXPECT_DOUBLE_EQ(gentle["applied"][2].get<double>(), 60.0) << gentle.dump();
    EXPECT_NE(gentle.value("reason", "").find("burst shortened to 60 s"), std::string::npos) << gentle.dump();
}

TEST(Seat, SigtermReturnsToNeutralBeforeExit) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    fovea::Commander c(r.d.runtime());
    ASSERT_EQ(c.move("chair", -18, 12).status, FOVEA_CMD_ACCEPTED);
    keep_until(c, [&] { return near(r.latest().pitch_deg, -18) && near(r.latest().roll_deg, 12); });
    ASSERT_TRUE(near(r.latest().pitch_deg, -18)) << r.latest().pitch_deg;
    std::thread killer([&] { r.d.stop(SIGTERM); }); // the client still holds the lease
    killer.join();
    auto last = r.latest(); // our mapping outlives the daemon
    EXPECT_NEAR(last.pitch_deg, 0, 1e-3);
    EXPECT_NEAR(last.roll_deg, 0, 1e-3);
    EXPECT_NE(r.d.log().find("stopping: the lease of"), std::string::npos) << r.d.log();
}

// A real seat driver (seat_serial over a pty) against fovea-sim's emulator
// whose feedback comes late (every other 20 Hz frame dropped: 100 ms gaps
// against a 70 ms timeout) and with garbage between frames: the daemon keeps the
// seat inside its envelope, the driver flags COMM_LOSS, and the eye stream
// beside it is not disturbed.
TEST(Seat, ADeviceThatAnswersLateOrWithGarbageStaysInsideTheEnvelope) {
    TempDir t;
    const std::string link = t.path + "/seat.tty", out = t.path + "/sim.out";
    const char* fb = "<255>R<Axis1a><Axis2a><Status><Fault>";
    pid_t sim = spawn({bin("fovea-sim"), "seat", "--transport", "serial", "--link", link, "--feedback", fb,
                       "--rate", "20", "--drop-every", "2", "--garbage-every", "0.05", "--truth",
                       t.path + "/truth.jsonl"},
                      out);
    ASSERT_TRUE(eventually([&] { return access(link.c_str(), F_OK) == 0; }, 5s)) << read_file(out);
    const std::string cfg = fmt::format(R"([udp]
enabled = false

[[device]]
name = "eye"
driver = "synthetic"
rate_hz = 250

[[device]]
name = "chair"
driver = "seat_serial"
path = "{}"
rate_hz = 100
feedback = "{}"
feedback_timeout_ms = 70

[device.seat]
pitch_max_deg = 20
roll_max_deg = 15
pitch_rate_dps = 40
roll_rate_dps = 40
)",
                                        link, fb);
    {
        DaemonProcess d(cfg);
        ASSERT_TRUE(eventually([&] {
            auto st = d.status();
            return st["devices"][1]["state"] == "streaming" && st["devices"][1]["seat"]["shaping"] == true;
        }, 6s)) << d.log();
        SegmentView v(d.runtime());
        const uint32_t state = *v.find("seat.state"), gaze = *v.find("gaze");
        const uint64_t from = v.write_seq(state), gaze0 = v.write_seq(gaze);
        fovea::Commander c(d.runtime());
        for (int k = 0; k < 60; ++k) { // 1.2 s of alternating full-scale-and-beyond targets
            auto rep = c.move("chair", (k & 1) ? 45 : -45, (k & 2) ? 30 : -30);
            ASSERT_NE(rep.status, FOVEA_CMD_REFUSED) << rep.reason;
            std::this_thread::sleep_for(20ms);
        }
        auto recs = v.read_from<fovea_seat_state>(state, from);
        ASSERT_GT(recs.size(), 50u);
        bool comm_loss = false;
        for (const auto& s : recs) {
            ASSERT_LE(std::fabs(s.cmd_pitch_deg), kPitchMax + 1e-4);
            ASSERT_LE(std::fabs(s.cmd_roll_deg), kRollMax + 1e-4);
            ASSERT_LE(std::fabs(s.cmd_pitch_rate_dps), kRate + 1e-3);
            comm_loss = comm_loss || (s.flags & FOVEA_SEAT_COMM_LOSS);
        }
        EXPECT_TRUE(comm_loss) << "late, dropped and garbled replies are flagged";
        EXPECT_GT(v.write_seq(gaze), gaze0 + 150) << "the eye stream kept its rate (250 Hz for 1.2 s)";
        EXPECT_EQ(d.status()["devices"][0]["state"], "streaming");
    }
    kill(sim, SIGTERM);
    waitpid(sim, nullptr, 0);
}

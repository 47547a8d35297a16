// The typed command path, client -> fovead -> device, against the synthetic
// actuator's plant: targets are reached within the declared limits at no
// more than the declared rate, clamped targets say so, stop holds, neutral
// returns; one controller per actuator; every bad command gets a clear
// refusal and changes nothing. Both ways in: JSON on the control socket and
// binary packets on the command socket.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "command_client.h"
#include "fovea/fovea.hpp"
#include "daemon_process.h"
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
name = "arm"
driver = "synthetic_actuator"
rate_hz = 500
axes = [{name = "pitch", unit = "deg", min = -20, max = 20, max_rate = 40, neutral = 0},
        {name = "yaw", unit = "deg", min = -10, max = 10, max_rate = 20, neutral = 2}]
)";

struct Rig {
    explicit Rig(const std::string& config = kConfig) : d(config) {}
    DaemonProcess d;
    bool up = eventually([this] {
        auto st = d.status();
        for (auto& dev : st["devices"])
            if (dev["state"] != "streaming") return false;
        return true;
    });
    SegmentView v{d.runtime()};
    uint32_t state = *v.find("actuator.state@arm");
    bool has_state = eventually([this] { return v.write_seq(state) > 0; });

    std::optional<fovea_actuator_state> latest() const { return v.latest<fovea_actuator_state>(state); }
    // Waits for a state record that applied command seq and satisfies pred.
    template <typename P>
    std::optional<fovea_actuator_state> wait_for(uint64_t seq, P pred, std::chrono::milliseconds t = 4s) {
        std::optional<fovea_actuator_state> out;
        eventually([&] {
            out = latest();
            return out && out->command_seq >= seq && pred(*out);
        }, t);
        return out && out->command_seq >= seq && pred(*out) ? out : std::nullopt;
    }
};

nlohmann::json set_target(Control& c, std::vector<double> t) {
    return c.request({{"cmd", "actuator"}, {"device", "arm"}, {"op", "set_target"}, {"target", t}});
}

} // namespace

TEST(Commands, TargetsAreReachedWithinTheRateLimit) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    auto s0 = r.latest();
    ASSERT_TRUE(s0);
    EXPECT_FLOAT_EQ(s0->position[0], 0);
    EXPECT_FLOAT_EQ(s0->position[1], 2) << "starts at the declared neutral";
    uint64_t from = r.v.write_seq(r.state);

    Control c(r.d.runtime());
    auto rep = set_target(c, {10, -5});
    ASSERT_EQ(rep["ok"], true) << rep.dump();
    EXPECT_EQ(rep["status"], "accepted");
    EXPECT_EQ(rep["applied"], nlohmann::json({10.0, -5.0}));
    const uint64_t seq = rep["command_seq"];
    auto at = r.wait_for(seq, [](auto& s) { return (s.h.flags & FOVEA_ACT_AT_TARGET) != 0; });
    ASSERT_TRUE(at) << "never reached the target";
    EXPECT_NEAR(at->position[0], 10, 1e-3);
    EXPECT_NEAR(at->position[1], -5, 1e-3);
    EXPECT_TRUE(at->h.flags & FOVEA_ACT_CONTROLLED);

    // Every step of the plant respects each axis' rate (40 and 20 deg/s), so
    // the 10 deg pitch move takes >= 0.25 s and the 7 deg yaw one >= 0.35 s.
    auto recs = r.v.read_from<fovea_actuator_state>(r.state, from);
    ASSERT_GT(recs.size(), 100u);
    int64_t t_start = 0;
    for (size_t i = 1; i < recs.size(); ++i) {
        const double dt = double(recs[i].h.t_device_ns - recs[i - 1].h.t_device_ns) * 1e-9;
        ASSERT_GT(dt, 0);
        ASSERT_LE(std::fabs(recs[i].position[0] - recs[i - 1].position[0]), 40 * dt + 1e-4) << i;
        ASSERT_LE(std::fabs(recs[i].position[1] - recs[i - 1].position[1]), 20 * dt + 1e-4) << i;
        ASSERT_EQ(recs[i].h.type, FOVEA_REC_ACTUATOR_STATE);
        if (!t_start && recs[i].command_seq == seq) t_start = recs[i - 1].h.t_device_ns;
    }
    ASSERT_NE(t_start, 0);
    int64_t t_yaw_done = 0;
    for (auto& s : recs)
        if (s.command_seq == seq && std::fabs(s.position[1] + 5) < 1e-3) {
            t_yaw_done = s.h.t_device_ns;
            break;
        }
    ASSERT_NE(t_yaw_done, 0);
    EXPECT_GE(double(t_yaw_done - t_start) * 1e-9, 0.35 - 0.005);
}

TEST(Commands, ClampStopAndNeutral) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    Control c(r.d.runtime());
    auto rep = set_target(c, {50, -3});
    ASSERT_EQ(rep["ok"], true) << rep.dump();
    EXPECT_EQ(rep["status"], "clamped");
    EXPECT_EQ(rep["applied"], nlohmann::json({20.0, -3.0}));
    EXPECT_NE(rep["reason"].get<std::string>().find("pitch 50 -> 20 deg"), std::string::npos) << rep.dump();
    auto s = r.wait_for(rep["command_seq"], [](auto& x) { return std::fabs(x.position[0] - 20) < 1e-3; });
    ASSERT_TRUE(s) << "the clamped target is where it went";

    rep = set_target(c, {-20, -3});
    ASSERT_EQ(rep["status"], "accepted");
    ASSERT_TRUE(r.wait_for(rep["command_seq"], [](auto& x) { return x.position[0] < 10; }));
    rep = c.request({{"cmd", "actuator"}, {"device", "arm"}, {"op", "stop"}});
    ASSERT_EQ(rep["status"], "accepted") << rep.dump();
    auto held = r.wait_for(rep["command_seq"], [](auto& x) { return (x.h.flags & FOVEA_ACT_HOLDING) != 0; });
    ASSERT_TRUE(held);
    EXPECT_GT(held->position[0], -20 + 1) << "stopped on the way";
    std::this_thread::sleep_for(200ms);
    auto later = r.latest();
    EXPECT_FLOAT_EQ(later->position[0], held->position[0]) << "a stopped actuator holds";
    EXPECT_FLOAT_EQ(later->velocity[0], 0);

    rep = c.request({{"cmd", "actuator"}, {"device", "arm"}, {"op", "neutral"}});
    ASSERT_EQ(rep["status"], "accepted") << rep.dump();
    auto n = r.wait_for(rep["command_seq"], [](auto& x) { return (x.h.flags & FOVEA_ACT_AT_TARGET) != 0; });
    ASSERT_TRUE(n);
    EXPECT_NEAR(n->position[0], 0, 1e-3);
    EXPECT_NEAR(n->position[1], 2, 1e-3);
}

TEST(Commands, OneControllerPerActuatorAndStopFromAnyone) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    auto a = std::make_unique<Control>(r.d.runtime());
    Control b(r.d.runtime());
    auto rep = set_target(*a, {5, 0});
    ASSERT_EQ(rep["status"], "accepted");
    const uint64_t seq = rep["command_seq"];
    auto busy = set_target(b, {-5, 0});
    EXPECT_EQ(busy["ok"], false);
    EXPECT_EQ(busy["code"], "busy");
    EXPECT_NE(busy["error"].get<std::string>().find("controlled by another connection (uid"), std::string::npos)
        << busy.dump();
    auto s = r.wait_for(seq, [](auto& x) { return (x.h.flags & FOVEA_ACT_AT_TARGET) != 0; });
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->position[0], 5, 1e-3) << "the refused target changed nothing";
    EXPECT_EQ(s->command_seq, seq);
    // The binary path sees the same controller.
    CommandSocket cs(r.d.runtime());
    auto br = cs.send_cmd(CommandSocket::make("arm", FOVEA_CMD_SET_TARGET, {1, 1}));
    EXPECT_EQ(br.status, FOVEA_CMD_REFUSED);
    EXPECT_EQ(br.error, FOVEA_CMD_EBUSY);
    // Stop is open to every operator; then the controller leaves and B may take over.
    EXPECT_EQ(b.request({{"cmd", "actuator"}, {"device", "arm"}, {"op", "stop"}})["status"], "accepted");
    a.reset();
    ASSERT_TRUE(eventually([&] { return set_target(b, {-5, 0})["status"] == "accepted"; }));
    EXPECT_TRUE(r.wait_for(0, [](auto& x) { return std::fabs(x.position[0] + 5) < 1e-3; }));
}

// A controller whose connection stays open but sends nothing loses the
// actuator after [daemon] controller_idle_s; the next operator takes it.
TEST(Commands, ASilentControllerLapses) {
    Rig r(std::string("[daemon]\ncontroller_idle_s = 2\n\n") + kConfig);
    ASSERT_TRUE(r.up && r.has_state);
    Control a(r.d.runtime()), b(r.d.runtime());
    ASSERT_EQ(set_target(a, {5, 0})["status"], "accepted");
    auto busy = set_target(b, {-5, 0});
    EXPECT_EQ(busy["code"], "busy") << busy.dump();
    EXPECT_NE(busy["error"].get<std::string>().find("; 2 s idle frees it"), std::string::npos) << busy.dump();
    std::this_thread::sleep_for(2200ms); // a says nothing
    auto taken = set_target(b, {-5, 0});
    ASSERT_EQ(taken["status"], "accepted") << taken.dump();
    EXPECT_TRUE(r.wait_for(taken["command_seq"], [](auto& x) { return std::fabs(x.position[0] + 5) < 1e-3; }));
    EXPECT_EQ(set_target(a, {5, 0})["code"], "busy") << "b controls it now";
    EXPECT_NE(r.d.log().find("control by uid"), std::string::npos) << "the lapse is logged: " << r.d.log();
}

// A refused command changes nothing, not even who controls the actuator
// (before: a command refused after its controller lapsed still dropped that
// controller, and logged the lapse). At 1 Hz the actuator takes its queued
// commands once a second, so stops from anyone fill its 16-entry queue and
// the next command is refused queue_full; only a command that is queued
// takes a lapsed controller's place.
TEST(Commands, ARefusedCommandLeavesALapsedControllerInPlace) {
    std::string cfg = std::string("[daemon]\ncontroller_idle_s = 0.3\n\n") + kConfig;
    cfg.replace(cfg.find("rate_hz = 500"), 13, "rate_hz = 1");
    Rig r(cfg);
    ASSERT_TRUE(r.up && r.has_state);
    Control a(r.d.runtime()), b(r.d.runtime());
    auto lapses = [&] {
        const std::string log = r.d.log();
        size_t n = 0;
        for (size_t at = log.find("lapsed after"); at != std::string::npos; at = log.find("lapsed after", at + 1)) ++n;
        return n;
    };
    auto stop = [](Control& c) { return c.request({{"cmd", "actuator"}, {"device", "arm"}, {"op", "stop"}}); };
    Control* owner = &a;
    Control* other = &b;
    ASSERT_EQ(set_target(*owner, {5, 0})["status"], "accepted");
    nlohmann::json refused;
    // A drain can fall between the queue filling and the command (rarely):
    // then that command took control as it may, and the two swap roles.
    for (int round = 0; round < 5 && refused.is_null(); ++round) {
        std::this_thread::sleep_for(400ms); // the owner says nothing past controller_idle_s
        const size_t before = lapses();
        bool full = false;
        for (int i = 0; i < 100 && !full; ++i) full = stop(*other)["code"] == "queue_full";
        ASSERT_TRUE(full) << "the 1 Hz actuator's queue never filled";
        auto rep = set_target(*other, {-5, 0});
        if (rep["status"] == "accepted") {
            std::swap(owner, other);
            continue;
        }
        ASSERT_EQ(rep["code"], "queue_full") << rep.dump();
        EXPECT_EQ(lapses(), before) << "the refused command took the lapsed controller's place: " << r.d.log();
        refused = rep;
    }
    ASSERT_FALSE(refused.is_null()) << "every round's queue drained before its command";
    // Once the queue drains, the next command is queued and takes over.
    const size_t before = lapses();
    nlohmann::json taken;
    EXPECT_TRUE(eventually([&] { return (taken = set_target(*other, {-5, 0}))["status"] == "accepted"; }))
        << taken.dump();
    EXPECT_EQ(lapses(), before + 1) << "the lapsed controller was still in place until now";
}

TEST(Commands, BinaryPathAcceptsClampsAndRefuses) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    CommandSocket cs(r.d.runtime());
    auto c = CommandSocket::make("arm", FOVEA_CMD_SET_TARGET, {-7, 12});
    c.client_seq = 77;
    auto rep = cs.send_cmd(c);
    EXPECT_EQ(rep.magic, FOVEA_CMD_MAGIC);
    EXPECT_EQ(rep.client_seq, 77u);
    EXPECT_EQ(rep.status, FOVEA_CMD_CLAMPED) << rep.reason;
    EXPECT_EQ(rep.axis_count, 2u);
    EXPECT_EQ(rep.applied[0], -7);
    EXPECT_EQ(rep.applied[1], 10);
    auto s = r.wait_for(rep.command_seq, [](auto& x) { return (x.h.flags & FOVEA_ACT_AT_TARGET) != 0; });
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->position[0], -7, 1e-3);
    EXPECT_NEAR(s->position[1], 10, 1e-3);

    // A newer client's longer packet: the known prefix counts.
    uint8_t longer[sizeof c + 40] = {};
    c.target[0] = -6;
    c.target[1] = 5;
    std::memcpy(longer, &c, sizeof c);
    EXPECT_EQ(cs.raw(longer, sizeof longer).status, FOVEA_CMD_ACCEPTED);
}

TEST(Commands, BadCommandsGetAClearAnswerAndChangeNothing) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    Control c(r.d.runtime());
    CommandSocket cs(r.d.runtime());
    auto before = r.latest();
    ASSERT_TRUE(before);
    struct Case {
        nlohmann::json req;
        std::string code, text;
    };
    const std::vector<Case> cases{
        {{{"cmd", "actuator"}, {"device", "nope"}, {"op", "stop"}}, "unknown_device", "no device named \"nope\""},
        {{{"cmd", "actuator"}, {"device", "eye"}, {"op", "stop"}}, "unsupported", "not an actuator (roles: eye)"},
        {{{"cmd", "actuator"}, {"device", "arm"}, {"op", "set_target"}, {"target", {1}}}, "malformed",
         "needs 2 value(s) (pitch, yaw), got 1"},
        {{{"cmd", "actuator"}, {"device", "arm"}, {"op", "set_target"}, {"target", {1, "x"}}}, "", "\"target\"[1] is not a number"},
        {{{"cmd", "actuator"}, {"device", "arm"}, {"op", "fly"}}, "", "unknown op \"fly\""},
        {{{"cmd", "actuator"}, {"device", 7}, {"op", "stop"}}, "", "\"device\" must be the name of a device"},
        {{{"cmd", "actuator"}, {"device", "arm"}}, "", "\"op\" must be one of"},
        {{{"cmd", "device"}, {"name", "arm"}, {"send", "HELLO"}}, "", "has no command channel"},
        {{{"cmd", "device"}, {"name", "ghost"}, {"send", "HELLO"}}, "", "no device named \"ghost\""},
        // A field of the wrong type names its key and what it must be.
        {{{"cmd", "actuator"}, {"device", "arm"}, {"op", "stop"}, {"client_seq", "x"}}, "",
         "\"client_seq\" must be a whole number >= 0"},
        {{{"cmd", "actuator"}, {"device", "arm"}, {"op", "stop"}, {"client_seq", -1}}, "",
         "\"client_seq\" must be a whole number >= 0"},
        {{{"cmd", "actuator"}, {"device", "arm"}, {"op", "burst"}, {"target", {1, 1}}, {"peak_accel", "fast"}}, "",
         "\"peak_accel\" must be a number"},
        {{{"cmd", "device"}, {"name", 5}, {"send", "HELLO"}}, "", "\"name\" must be a string"},
        {{{"cmd", "subscribe"}, {"streams", {"gaze@ghost"}}}, "", "unknown stream \"gaze@ghost\""},
        {{{"cmd", "subscribe"}, {"streams", {99}}}, "", "bad stream 99"},
    };
    for (const Case& k : cases) {
        SCOPED_TRACE(k.req.dump());
        auto rep = c.request(k.req);
        EXPECT_EQ(rep["ok"], false);
        EXPECT_NE(rep["error"].get<std::string>().find(k.text), std::string::npos) << rep.dump();
        if (!k.code.empty()) {
            EXPECT_EQ(rep["code"], k.code);
        }
    }
    // Binary: short, bad magic, other version, NaN, unknown op, unterminated name.
    fovea_command good = CommandSocket::make("arm", FOVEA_CMD_SET_TARGET, {1, 1});
    EXPECT_NE(std::string(cs.raw(&good, 10).reason).find("shorter than its"), std::string::npos);
    auto bad = good;
    bad.magic = 0x12345678;
    EXPECT_NE(std::string(cs.send_cmd(bad).reason).find("bad command magic"), std::string::npos);
    bad = good;
    bad.version = 9;
    EXPECT_NE(std::string(cs.send_cmd(bad).reason).find("command version 9"), std::string::npos);
    bad = good;
    bad.target[1] = NAN;
    auto nan = cs.send_cmd(bad);
    EXPECT_EQ(nan.error, FOVEA_CMD_EMALFORMED);
    EXPECT_NE(std::string(nan.reason).find("yaw is not a finite number"), std::string::npos) << nan.reason;
    bad = good;
    bad.op = 42;
    EXPECT_NE(std::string(cs.send_cmd(bad).reason).find("unknown op 42"), std::string::npos);
    bad = good;
    std::memset(bad.device, 'a', sizeof bad.device);
    EXPECT_EQ(cs.send_cmd(bad).error, FOVEA_CMD_EMALFORMED);
    bad = good;
    bad.axis_count = 200;
    EXPECT_EQ(cs.send_cmd(bad).error, FOVEA_CMD_EMALFORMED);
    for (const auto& rep : {cs.send_cmd(bad)}) EXPECT_EQ(rep.status, FOVEA_CMD_REFUSED);

    // Nothing reached the plant, and both connections still serve.
    std::this_thread::sleep_for(100ms);
    auto after = r.latest();
    EXPECT_EQ(after->command_seq, before->command_seq);
    EXPECT_FLOAT_EQ(after->target[0], before->target[0]);
    EXPECT_FLOAT_EQ(after->target[1], before->target[1]);
    EXPECT_EQ(c.request({{"cmd", "ping"}})["ok"], true);
    EXPECT_EQ(cs.send_cmd(good).status, FOVEA_CMD_ACCEPTED);
}

TEST(Commands, TheCAndCppClientsSendCommands) {
    Rig r;
    ASSERT_TRUE(r.up && r.has_state);
    fovea::Commander cm(r.d.runtime());
    auto rep = cm.set_target("arm", {3, 1});
    EXPECT_EQ(rep.status, FOVEA_CMD_ACCEPTED) << rep.reason;
    EXPECT_TRUE(r.wait_for(rep.command_seq, [](auto& x) { return std::fabs(x.position[0] - 3) < 1e-3; }));
    auto bad = cm.set_target("nope", {1});
    EXPECT_EQ(bad.status, FOVEA_CMD_REFUSED);
    EXPECT_STREQ(bad.reason, "no device named \"nope\"");
    // The C call reports a refusal as FOVEA_ERR_DAEMON with the reason.
    fovea_commander* c = nullptr;
    ASSERT_EQ(fovea_command_open(&c, r.d.runtime().c_str()), FOVEA_OK);
    fovea_command_reply cr{};
    EXPECT_EQ(fovea_actuator_stop(c, "eye", &cr), FOVEA_ERR_DAEMON);
    EXPECT_NE(std::string(fovea_last_error()).find("not an actuator"), std::string::npos);
    EXPECT_EQ(fovea_actuator_neutral(c, "arm", &cr), FOVEA_ERR_DAEMON) << "the C++ connection controls it";
    EXPECT_EQ(cr.error, FOVEA_CMD_EBUSY);
    EXPECT_EQ(fovea_actuator_stop(c, "arm", &cr), FOVEA_OK);
    EXPECT_EQ(cr.status, FOVEA_CMD_ACCEPTED);
    fovea_command_close(c);
}

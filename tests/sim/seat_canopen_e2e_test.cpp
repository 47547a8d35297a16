// The CANopen seat driver against the CiA 402 emulator on the Unix test bus
// (the kernel's struct can_frame per packet; this VM has no SocketCAN), and
// the SocketCAN backend itself where a vcan0 exists. Truth: the emulator's
// model and the frames it received.
#include <gtest/gtest.h>

#include <fcntl.h>

#include <cmath>
#include <optional>

#include "canopen/can_bus.h"
#include "canopen/codec.h"
#include "e2e_util.h"
#include "seat_driver.h"
#include "fovea_seat.h"
#include "seat_canopen_emulator.h"

using namespace fovea;
using namespace fovea::test;
namespace co = fovea::seat_canopen;

namespace {

sim::SeatCanopenEmuOptions emu_opts(const std::string& tag) {
    sim::SeatCanopenEmuOptions o;
    o.bus = "unix:" + unique_path(tag) + ".sock";
    o.seat.truth_path = unique_path(tag) + ".truth.jsonl";
    return o;
}

std::string table(const sim::SeatCanopenEmuOptions& o, const std::string& extra = "") {
    return fmt::format("{{driver=\"seat_canopen\", bus=\"{}\", nodes=[1, 2], rate_hz=100{}}}", o.bus, extra);
}

// The host's SDO downloads to node n, in order: (index, sub, value).
std::vector<std::tuple<uint16_t, uint8_t, uint32_t>> downloads(const std::vector<co::CanFrame>& fr, uint8_t n) {
    std::vector<std::tuple<uint16_t, uint8_t, uint32_t>> v;
    for (const auto& f : fr)
        if (auto s = co::parse_sdo(f); s && s->kind == co::Sdo::Download && s->node == n)
            v.emplace_back(s->index, s->sub, s->value);
    return v;
}

void move_and_check(bool csp) {
    auto o = emu_opts(csp ? "co-csp" : "co-pp");
    sim::SeatCanopenEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    {
        Seat seat(table(o, csp ? "" : ", mode=\"pp\""));
        ASSERT_TRUE(seat.wait_for([](const fovea_seat_state& s) { return s.flags & FOVEA_SEAT_ENABLED; }, 3000, Seat::newest));
        seat.command(DeviceCommand::SetTarget, 14, -9, 3);
        auto there = seat.wait_for(
            [](const fovea_seat_state& s) {
                return s.command_seq == 3 && std::fabs(s.pitch_deg - 14) < 0.2 && std::fabs(s.roll_deg + 9) < 0.2;
            },
            4000, Seat::newest);
        ASSERT_TRUE(there);
        const fovea_seat_state s = *there;
        EXPECT_TRUE(s.flags & FOVEA_SEAT_HOMED);
        EXPECT_FALSE(s.flags & (FOVEA_SEAT_FAULT | FOVEA_SEAT_COMM_LOSS | FOVEA_SEAT_ESTOP));
        auto tr = read_jsonl(o.seat.truth_path);
        EXPECT_NEAR(tr.back()["pitch_deg"].get<double>(), s.pitch_deg, 0.2);
        EXPECT_DOUBLE_EQ(tr.back()["target_pitch_deg"].get<double>(), 14.0);
    }
    dev.finish();
    // The set-up the driver did, as the drive saw it (pitch node).
    auto d = downloads(emu.host_frames(), 1);
    auto has = [&](uint16_t i, uint8_t sub, uint32_t v) {
        return std::find(d.begin(), d.end(), std::make_tuple(i, sub, v)) != d.end();
    };
    EXPECT_TRUE(has(0x1017, 0, 100));                          // producer heartbeat
    EXPECT_TRUE(has(0x1016, 1, (127u << 16) | 300));          // the drive watches the host's heartbeat
    EXPECT_TRUE(has(0x6060, 0, csp ? 8 : 1));                  // mode
    EXPECT_TRUE(has(0x607D, 1, uint32_t(-30000)));             // software limits = the axis limits
    EXPECT_TRUE(has(0x607D, 2, 30000));
    // The PDO was switched off before its mapping changed, and on after.
    auto pos = [&](uint16_t i, uint8_t sub, uint32_t v) {
        return std::find(d.begin(), d.end(), std::make_tuple(i, sub, v)) - d.begin();
    };
    EXPECT_LT(pos(0x1400, 1, 0x80000201u), pos(0x1600, 1, 0x60400010u));
    EXPECT_LT(pos(0x1600, 0, 2), pos(0x1400, 1, 0x201u));
    EXPECT_TRUE(has(0x1016, 1, 0)); // close(): the watchdog off before a clean stop
    size_t syncs = 0;
    for (const auto& f : emu.host_frames()) syncs += f.id == co::kSync;
    if (csp) {
        EXPECT_GT(syncs, 50u);
    } else {
        EXPECT_EQ(syncs, 0u);
    }
}

} // namespace

TEST(SeatCanopenE2E, CyclicSynchronousPositionMoveAndTheSetUpTheDriveSaw) { move_and_check(true); }
TEST(SeatCanopenE2E, ProfilePositionMoveWithTheSetpointHandshake) { move_and_check(false); }

TEST(SeatCanopenE2E, DriveFaultIsLatchedWithItsEmcyCodeUntilNeutral) {
    auto o = emu_opts("co-fault");
    o.seat.faults.fault_at_s = 0.6;
    o.seat.faults.fault_code = 0x2310; // over-current
    sim::SeatCanopenEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(table(o));
    ASSERT_TRUE(seat.wait_for(
        [](const fovea_seat_state& s) {
            return (s.flags & FOVEA_SEAT_FAULT) && s.fault_code == 0x2310 && !(s.flags & FOVEA_SEAT_ENABLED);
        },
        4000, Seat::newest));
    sleep_ms(200);
    EXPECT_TRUE(seat.last().flags & FOVEA_SEAT_FAULT); // latched: no reset by itself
    EXPECT_TRUE(seat.r.has_status("EMCY 0x2310"));
    seat.command(DeviceCommand::Neutral, 0, 0, 9);
    ASSERT_TRUE(seat.wait_for(
        [](const fovea_seat_state& s) {
            return (s.flags & FOVEA_SEAT_ENABLED) && !(s.flags & FOVEA_SEAT_FAULT) && s.fault_code == 0 &&
                   s.command_seq == 9;
        },
        3000, Seat::newest));
}

TEST(SeatCanopenE2E, AReleasedEstopDoesNotRestartTheSeatUntilNeutral) {
    auto o = emu_opts("co-estop");
    o.seat.faults.estop_at_s = 0.5;
    o.seat.faults.estop_ms = 200;
    sim::SeatCanopenEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(table(o));
    auto pressed = seat.wait_for([](const fovea_seat_state& s) { return s.flags & FOVEA_SEAT_ESTOP; }, 4000, Seat::newest);
    ASSERT_TRUE(pressed);
    EXPECT_FALSE(pressed->flags & FOVEA_SEAT_ENABLED);
    sleep_ms(700); // the button was released 0.2 s after it was pressed: the drives stay in quick stop
    EXPECT_FALSE(seat.last().flags & FOVEA_SEAT_ENABLED);
    EXPECT_TRUE(seat.last().flags & FOVEA_SEAT_ESTOP);
    seat.command(DeviceCommand::Neutral, 0, 0, 4);
    ASSERT_TRUE(seat.wait_for(
        [](const fovea_seat_state& s) { return (s.flags & FOVEA_SEAT_ENABLED) && !(s.flags & FOVEA_SEAT_ESTOP); }, 3000, Seat::newest));
}

TEST(SeatCanopenE2E, CommLossIsFlaggedAndMalformedFramesIgnored) {
    auto o = emu_opts("co-loss");
    o.seat.faults.comm_loss_at_s = 0.8;
    o.seat.faults.comm_loss_ms = 300;
    o.seat.faults.garbage_every_s = 0.05;
    sim::SeatCanopenEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(table(o));
    auto lost = seat.wait_for([](const fovea_seat_state& s) { return s.flags & FOVEA_SEAT_COMM_LOSS; }, 4000, Seat::newest);
    ASSERT_TRUE(lost);
    EXPECT_TRUE(std::isnan(lost->pitch_deg));
    ASSERT_TRUE(seat.wait_for(
        [](const fovea_seat_state& s) { return !(s.flags & FOVEA_SEAT_COMM_LOSS) && std::isfinite(s.pitch_deg); },
        3000, Seat::newest));
    std::lock_guard<std::mutex> l(seat.r.m);
    for (const auto& s : seat.states)
        if (std::isfinite(s.pitch_deg)) {
            EXPECT_LT(std::fabs(s.pitch_deg), 0.5); // 0x7FFFFFFF from a 3-byte "TPDO" never got in
        }
}

TEST(SeatCanopenE2E, TheDrivesHeartbeatConsumerTakesTheSeatToNeutralWhenTheHostDies) {
    // A host that arms the watchdog, moves the seat and falls silent (a
    // crashed daemon): the frames by hand, with the codec.
    auto o = emu_opts("co-wd");
    sim::SeatCanopenEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    auto bus = co::open_can_bus(o.bus);
    auto sdo_ok = [&](const co::CanFrame& req) {
        bus->send(req);
        co::CanFrame f;
        for (int i = 0; i < 100; ++i)
            if (bus->recv(f, 10, nullptr))
                if (auto s = co::parse_sdo(f); s && s->kind == co::Sdo::DownloadAck) return true;
        return false;
    };
    for (uint8_t n : {1, 2}) {
        ASSERT_TRUE(sdo_ok(co::sdo_download(n, 0x1016, 1, (127u << 16) | 150, 4)));
        ASSERT_TRUE(sdo_ok(co::sdo_download(n, 0x6060, 0, 8, 1)));
        ASSERT_TRUE(sdo_ok(co::sdo_download(n, 0x1800, 2, 1, 1)));
    }
    bus->send(co::nmt(co::kNmtStart, 0));
    for (uint16_t cw : {0x0006, 0x0007, 0x000F, 0x000F, 0x000F}) {
        for (uint8_t n : {1, 2}) bus->send(co::rpdo1(n, {cw, n == 1 ? 20000 : 0}));
        bus->send(co::sync());
        bus->send(co::heartbeat(127, co::kOperational));
        sleep_ms(20);
    }
    for (int i = 0; i < 30; ++i) { // 0.3 s of a live host: the seat heads for 20 deg
        bus->send(co::rpdo1(1, {0x000F, 20000}));
        bus->send(co::rpdo1(2, {0x000F, 0}));
        bus->send(co::sync());
        if (i % 5 == 0) bus->send(co::heartbeat(127, co::kOperational));
        sleep_ms(10);
    }
    bool emcy = false; // then silence
    const int64_t end = mono_ns() + 800'000'000;
    co::CanFrame f;
    while (mono_ns() < end)
        if (bus->recv(f, 20, nullptr))
            if (auto e = co::parse_emcy(f); e && e->code == 0x8130) emcy = true;
    dev.finish();
    EXPECT_TRUE(emcy);
    auto tr = read_jsonl(o.seat.truth_path);
    double peak = 0;
    for (const auto& t : tr) peak = std::max(peak, t["pitch_deg"].get<double>());
    EXPECT_GT(peak, 5.0); // it did move while the host lived
    EXPECT_TRUE(tr.back()["device_watchdog"].get<bool>());
    EXPECT_DOUBLE_EQ(tr.back()["target_pitch_deg"].get<double>(), 0.0);
    EXPECT_LT(tr.back()["pitch_deg"].get<double>(), peak); // on its way back (or there)
}

TEST(SeatCanopenE2E, ConfigErrorsNameTheKey) {
    EXPECT_THROW(sim::make_adaptor("{driver=\"seat_canopen\", bus=\"can0\"}"), ConfigError);
    EXPECT_THROW(sim::make_adaptor("{driver=\"seat_canopen\", bus=\"unix:/x\", nodes=[3, 3]}"), ConfigError);
    EXPECT_THROW(sim::make_adaptor("{driver=\"seat_canopen\", bus=\"unix:/x\", mode=\"csv\"}"), ConfigError);
    EXPECT_THROW(sim::make_adaptor("{driver=\"seat_canopen\", bus=\"unix:/x\", pitch={min=-70, max=10}}"), ConfigError);
    // fuzz_seat_modbus: a denormal counts_per_deg turned every count into inf degrees
    try {
        sim::make_adaptor("{driver=\"seat_canopen\", bus=\"unix:/x\", counts_per_deg=1e-30}");
        FAIL() << "counts_per_deg = 1e-30 must be refused";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("counts_per_deg"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(sim::make_adaptor("{driver=\"seat_canopen\", bus=\"unix:/x\", counts_per_deg=-0.001}"));
    try {
        sim::make_adaptor("{driver=\"seat_canopen\", bus=\"unix:/x\", heartbeat_ms=200, consumer_timeout_ms=100}");
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("consumer_timeout_ms"), std::string::npos);
    }
}

// A drive that acknowledges every SDO request as a download, reads too (the
// ack's reserved bytes 0xFF): the driver must refuse the answer, not take
// 0xFFFFFFFF as the drive's position (fuzz_seat_canopen showed the codec
// gave the reserved bytes out as a value; the driver took any answer).
TEST(SeatCanopenE2E, ADownloadAcknowledgeToAReadIsRefusedNotTakenAsAValue) {
    const std::string spec = "unix:" + unique_path("co-kind") + ".sock";
    co::UnixCanListener listener(spec);
    Background drive([&](std::atomic<bool>& stop) {
        auto bus = listener.accept(5000);
        if (!bus) return;
        co::CanFrame f;
        try {
            while (!stop.load())
                if (bus->recv(f, 20, nullptr))
                    if (auto s = co::parse_sdo(f); s && (s->kind == co::Sdo::Download || s->kind == co::Sdo::Upload)) {
                        co::CanFrame ack = co::sdo_download_ack(s->node, s->index, s->sub);
                        for (int i = 4; i < 8; ++i) ack.data[i] = 0xFF;
                        bus->send(ack);
                    }
        } catch (const DeviceError&) { // the driver hung up
        }
    });
    auto a = sim::make_adaptor(fmt::format("{{driver=\"seat_canopen\", bus=\"{}\", nodes=[1, 2]}}", spec));
    try {
        a->open();
        ADD_FAILURE() << "a read answered by a download acknowledge must fail the open";
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("0x6064:00: a read answered by a download acknowledge"), std::string::npos)
            << e.what();
    }
    a.reset();
    drive.finish();
}

// SocketCAN: CAN_RAW on vcan0 where the kernel has it (modprobe vcan; ip link
// add dev vcan0 type vcan; ip link set up vcan0). This VM's kernel has no CAN.
TEST(SeatCanopenSocketCan, FramesGoRoundAVcanInterface) {
    std::unique_ptr<co::CanBus> a, b;
    try {
        a = co::open_can_bus("socketcan:vcan0");
        b = co::open_can_bus("socketcan:vcan0");
    } catch (const DeviceError& e) {
        GTEST_SKIP() << "no SocketCAN vcan0 here (" << e.what() << "): the CAN_RAW backend is untested on this machine";
    }
    const co::CanFrame f = co::sdo_download(1, 0x6060, 0, 8, 1);
    ASSERT_TRUE(a->send(f));
    co::CanFrame g;
    ASSERT_TRUE(b->recv(g, 500, nullptr));
    EXPECT_EQ(g.id, f.id);
    EXPECT_EQ(g.len, f.len);
    EXPECT_EQ(0, std::memcmp(g.data, f.data, 8));
}

// Issue 11's first pattern (throw after acquire): a bus listener that cannot
// bind threw from its constructor and kept its socket.
TEST(SeatCanopenBus, AListenerThatCannotBindDoesNotKeepItsSocket) {
    auto open_fds = [] {
        int n = 0;
        for (int f = 0; f < 4096; ++f) n += fcntl(f, F_GETFD) != -1;
        return n;
    };
    const int before = open_fds();
    for (int i = 0; i < 50; ++i)
        EXPECT_THROW(fovea::seat_canopen::UnixCanListener("unix:/nonexistent-fovea-dir/bus"), std::runtime_error);
    EXPECT_EQ(open_fds(), before);
}

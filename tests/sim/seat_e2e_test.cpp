// The seat drivers end to end against the seat emulators, over the real
// transports: a pty with termios (serial, Modbus RTU through libmodbus on
// both ends) and loopback TCP (Modbus TCP). What the driver publishes must
// be what the emulator's model did (its ground truth); the emulator's fault
// flags (comm loss, late, missing and garbled replies, drive fault, e-stop)
// must show as flags and clear status, never as a crash or a hang.
#include <gtest/gtest.h>

#include <modbus/modbus.h>

#include <cmath>
#include <optional>

#include "e2e_util.h"
#include "seat_driver.h"
#include "fovea_seat.h"
#include "seat_modbus_emulator.h"
#include "seat_serial_emulator.h"

using namespace fovea;
using namespace fovea::test;

namespace {

// Every measured attitude the driver published is one the model had (a
// truth line within 2 s carries it, to the wire's resolution; the window
// only bounds the search, a loaded host may read late).
void expect_measurements_from_truth(const std::vector<fovea_seat_state>& st, const std::string& truth, double tol) {
    auto tr = read_jsonl(truth);
    ASSERT_FALSE(tr.empty());
    size_t checked = 0;
    for (const auto& s : st) {
        if (!std::isfinite(s.pitch_deg)) continue;
        bool found = false;
        for (const auto& t : tr) {
            if (std::llabs(t["t_ns"].get<int64_t>() - s.h.t_host_ns) > 2'000'000'000) continue;
            if (std::fabs(t["pitch_deg"].get<double>() - s.pitch_deg) <= tol &&
                std::fabs(t["roll_deg"].get<double>() - s.roll_deg) <= tol) {
                found = true;
                break;
            }
        }
        EXPECT_TRUE(found) << "published pitch " << s.pitch_deg << " roll " << s.roll_deg << " is no model state";
        ++checked;
    }
    EXPECT_GT(checked, 10u);
}

constexpr const char* kFeedback = "<255>R<Axis1a><Axis2a><Status><Fault>";

sim::SeatSerialEmuOptions serial_opts(const std::string& link) {
    sim::SeatSerialEmuOptions o;
    o.link = link;
    o.feedback = kFeedback;
    o.seat.truth_path = link + ".truth.jsonl";
    return o;
}

std::string serial_table(const std::string& path, const std::string& extra = "") {
    return fmt::format("{{driver=\"seat_serial\", path=\"{}\", rate_hz=100, feedback=\"{}\", feedback_timeout_ms=150{}}}",
                       path, kFeedback, extra);
}

} // namespace

TEST(SeatSerialE2E, TheSeatGoesWhereCommandedAndTheDriverReportsTheModel) {
    auto o = serial_opts(unique_path("seat-serial"));
    sim::SeatSerialEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    {
        Seat seat(serial_table(emu.path()));
        ASSERT_TRUE(seat.wait_for([](const fovea_seat_state& s) { return std::isfinite(s.pitch_deg); }, 3000, Seat::any_record));
        seat.move(12, -7, 41);
        auto there = seat.wait_for(
            [](const fovea_seat_state& s) {
                return s.command_seq == 41 && std::fabs(s.pitch_deg - 12) < 0.2 && std::fabs(s.roll_deg + 7) < 0.2;
            },
            4000, Seat::any_record);
        ASSERT_TRUE(there);
        auto st = seat.snapshot();
        const fovea_seat_state& last = *there;
        EXPECT_EQ(last.h.type, FOVEA_REC_SEAT_STATE);
        EXPECT_FLOAT_EQ(last.cmd_pitch_deg, 12);
        EXPECT_FLOAT_EQ(last.cmd_roll_deg, -7);
        EXPECT_TRUE(last.flags & FOVEA_SEAT_ENABLED);
        EXPECT_TRUE(last.flags & FOVEA_SEAT_HOMED);
        EXPECT_TRUE(last.flags & FOVEA_SEAT_CONTROLLED);
        EXPECT_FALSE(last.flags & FOVEA_SEAT_COMM_LOSS);
        expect_measurements_from_truth(st, o.seat.truth_path, 120.0 / 65535);
    } // close(): neutral, then the stop string
    sleep_ms(100);
    dev.finish();
    // Counted once the emulator's thread is joined (its counters are its own
    // until then, and how many frames it had read by the target depends on the
    // host's load): only the start and stop strings (they share the output's
    // <255><255> prefix, 2 bytes each) fail to parse as output frames; every
    // frame arrived whole.
    EXPECT_LE(emu.bad_bytes(), 4u);
    EXPECT_GT(emu.frames_received(), 20u);
    auto tr = read_jsonl(o.seat.truth_path);
    EXPECT_DOUBLE_EQ(tr.back()["target_pitch_deg"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(tr.back()["target_roll_deg"].get<double>(), 0.0);
}

TEST(SeatSerialE2E, CommLossIsFlaggedAndClears) {
    auto o = serial_opts(unique_path("seat-serial-loss"));
    o.seat.faults.comm_loss_at_s = 0.5;
    o.seat.faults.comm_loss_ms = 600;
    sim::SeatSerialEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(serial_table(emu.path()));
    ASSERT_TRUE(seat.wait_for([](const fovea_seat_state& s) { return s.flags & FOVEA_SEAT_COMM_LOSS; }, 4000, Seat::any_record));
    // ... and feedback after it again, without a reconnect.
    ASSERT_TRUE(seat.wait_for(
        [&](const fovea_seat_state& s) {
            static bool seen_loss = false;
            if (s.flags & FOVEA_SEAT_COMM_LOSS) seen_loss = true;
            return seen_loss && !(s.flags & FOVEA_SEAT_COMM_LOSS) && std::isfinite(s.pitch_deg);
        },
        4000, Seat::any_record));
    for (const auto& s : seat.snapshot())
        if (s.flags & FOVEA_SEAT_COMM_LOSS) {
            EXPECT_TRUE(std::isnan(s.pitch_deg)); // unknown, not stale
        }
    seat.r.finish();
    EXPECT_EQ(seat.r.lost_events(), 0u);
}

TEST(SeatSerialE2E, GarbledFeedbackIsSkippedAndDriveFaultAndEstopShow) {
    auto o = serial_opts(unique_path("seat-serial-garbage"));
    o.seat.faults.garbage_every_s = 0.05;
    o.seat.faults.garbage_start = 37;
    o.seat.faults.fault_at_s = 0.8;
    o.seat.faults.fault_code = 0x42;
    sim::SeatSerialEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(serial_table(emu.path()));
    ASSERT_TRUE(seat.wait_for(
        [](const fovea_seat_state& s) { return (s.flags & FOVEA_SEAT_FAULT) && s.fault_code == 0x42; }, 4000, Seat::any_record));
    auto st = seat.snapshot();
    size_t good = 0;
    for (const auto& s : st) good += std::isfinite(s.pitch_deg);
    EXPECT_GT(good, 20u);
    for (const auto& s : st) // garbage never decodes into an attitude outside the model's
        if (std::isfinite(s.pitch_deg)) {
            EXPECT_LT(std::fabs(s.pitch_deg), 1.0);
        }
}

namespace {

sim::SeatModbusEmuOptions modbus_opts(bool tcp, const std::string& tag) {
    sim::SeatModbusEmuOptions o;
    o.tcp = tcp;
    o.link = tcp ? "" : unique_path(tag);
    o.seat.truth_path = unique_path(tag) + ".truth.jsonl";
    return o;
}

std::string modbus_table(const sim::SeatModbusEmulator& e, bool tcp, const std::string& extra = "") {
    return tcp ? fmt::format("{{driver=\"seat_modbus\", transport=\"tcp\", port={}, rate_hz=50{}}}", e.port(), extra)
               : fmt::format("{{driver=\"seat_modbus\", transport=\"rtu\", path=\"{}\", rate_hz=50{}}}", e.path(), extra);
}

void modbus_move(bool tcp) {
    auto o = modbus_opts(tcp, tcp ? "mb-tcp" : "mb-rtu");
    sim::SeatModbusEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(modbus_table(emu, tcp));
    seat.move(-15, 9.5, 5);
    auto there = seat.wait_for(
        [](const fovea_seat_state& s) {
            return s.command_seq == 5 && std::fabs(s.pitch_deg + 15) < 0.2 && std::fabs(s.roll_deg - 9.5) < 0.2;
        },
        4000, Seat::any_record);
    ASSERT_TRUE(there);
    auto st = seat.snapshot();
    EXPECT_TRUE(there->flags & FOVEA_SEAT_ENABLED); // the driver set the enable coil
    EXPECT_FALSE(there->flags & FOVEA_SEAT_COMM_LOSS);
    expect_measurements_from_truth(st, o.seat.truth_path, 0.005 + 1e-6); // 0.01 deg counts
    // The driver armed the device's own watchdog: a second client reads it.
    if (tcp) {
        modbus_t* c = modbus_new_tcp("127.0.0.1", emu.port());
        ASSERT_EQ(modbus_connect(c), 0);
        uint16_t v = 0;
        ASSERT_EQ(modbus_read_registers(c, 3, 1, &v), 1);
        EXPECT_EQ(v, 250);
        modbus_close(c);
        modbus_free(c);
    }
}

} // namespace

TEST(SeatModbusE2E, TcpMoveMatchesTheModel) { modbus_move(true); }
TEST(SeatModbusE2E, RtuOverAPtyMoveMatchesTheModel) { modbus_move(false); }

// fuzz_seat_modbus: counts_per_deg = 1e-30 (or a denormal) passed the
// config and decoded every nonzero count to inf degrees in seat.state.
TEST(SeatModbusE2E, CountsPerDegreeBelowAThousandthIsAConfigError) {
    try {
        sim::make_adaptor("{driver=\"seat_modbus\", transport=\"tcp\", counts_per_deg=1e-30}");
        FAIL() << "counts_per_deg = 1e-30 must be refused";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("counts_per_deg"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(sim::make_adaptor("{driver=\"seat_modbus\", transport=\"tcp\", counts_per_deg=0.001}"));
}

TEST(SeatModbusE2E, LateMissingAndGarbledRepliesAreCommLossNotACrash) {
    auto o = modbus_opts(false, "mb-rtu-bad");
    o.seat.faults.drop_every = 7;
    o.seat.faults.garbage_every_s = 0.3;
    sim::SeatModbusEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(modbus_table(emu, false));
    seat.move(5, 5, 1);
    ASSERT_TRUE(seat.wait_for([](const fovea_seat_state& s) { return std::fabs(s.pitch_deg - 5) < 0.2; }, 5000, Seat::any_record));
    auto st = seat.snapshot();
    // A failed feedback read leaves the tick unmeasured (NaN); a bad reply to
    // the setpoint or heartbeat write flags it too, with the reading intact.
    size_t loss = 0, unmeasured = 0, good = 0;
    for (const auto& s : st) {
        if (std::isnan(s.pitch_deg)) {
            ++unmeasured;
            EXPECT_TRUE(s.flags & FOVEA_SEAT_COMM_LOSS) << "an unmeasured tick is a comm loss";
        } else {
            EXPECT_GE(s.pitch_deg, -0.2) << "a reading is the model's, loss or not";
            EXPECT_LE(s.pitch_deg, 5.2);
        }
        if (s.flags & FOVEA_SEAT_COMM_LOSS) ++loss;
        else ++good;
    }
    EXPECT_GT(unmeasured, 0u);
    EXPECT_GE(loss, unmeasured);
    EXPECT_GT(good, loss);
    seat.r.finish();
    EXPECT_EQ(seat.r.lost_events(), 0u); // single bad replies never drop the device
    EXPECT_TRUE(seat.r.has_status("timed out") || seat.r.has_status("CRC") || seat.r.has_status("Invalid"));
}

TEST(SeatModbusE2E, RepliesLaterThanTheTimeoutAreFlaggedEveryTick) {
    auto o = modbus_opts(true, "mb-tcp-late");
    o.seat.faults.reply_delay_ms = 60;
    sim::SeatModbusEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(modbus_table(emu, true, ", timeout_ms=30, lost_after_ms=800"));
    // open() itself needs answers: it fails (late = missing), the loop retries.
    for (int i = 0; i < 300 && seat.r.lost_events() == 0; ++i) sleep_ms(10);
    seat.r.finish();
    EXPECT_GE(seat.r.lost_events(), 1u);
    EXPECT_TRUE(seat.snapshot().empty());
}

TEST(SeatModbusE2E, DriveFaultAndEstopAreFlagsWithTheAlarmCode) {
    auto o = modbus_opts(true, "mb-tcp-fault");
    o.seat.faults.fault_at_s = 0.4;
    o.seat.faults.fault_code = 0x7310;
    o.seat.faults.estop_at_s = 0.8;
    sim::SeatModbusEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    Seat seat(modbus_table(emu, true));
    ASSERT_TRUE(seat.wait_for(
        [](const fovea_seat_state& s) {
            return (s.flags & FOVEA_SEAT_FAULT) && (s.flags & FOVEA_SEAT_ESTOP) && s.fault_code == 0x7310 &&
                   !(s.flags & FOVEA_SEAT_ENABLED);
        },
        4000, Seat::any_record));
}

TEST(SeatModbusE2E, TheDevicesCommTimeoutReturnsTheSeatToNeutralWhenTheHostDies) {
    // A host that arms the watchdog, sends a target and then vanishes without
    // a word (a crashed daemon): real libmodbus as the client.
    auto o = modbus_opts(true, "mb-tcp-wd");
    sim::SeatModbusEmulator emu(o);
    emu.start();
    Background dev([&](std::atomic<bool>& stop) { emu.run(stop); });
    modbus_t* c = modbus_new_tcp("127.0.0.1", emu.port());
    ASSERT_EQ(modbus_connect(c), 0);
    ASSERT_EQ(modbus_write_register(c, 3, 150), 1);
    ASSERT_EQ(modbus_write_bit(c, 0, 1), 1);
    const uint16_t tgt[2] = {2000, uint16_t(-1000)};
    ASSERT_EQ(modbus_write_registers(c, 0, 2, tgt), 2);
    sleep_ms(100);
    modbus_close(c);
    modbus_free(c);
    sleep_ms(600);
    dev.finish();
    auto tr = read_jsonl(o.seat.truth_path);
    bool moved_toward = false;
    for (const auto& t : tr) moved_toward = moved_toward || t["target_pitch_deg"].get<double>() == 20.0;
    EXPECT_TRUE(moved_toward);
    EXPECT_TRUE(tr.back()["device_watchdog"].get<bool>());
    EXPECT_DOUBLE_EQ(tr.back()["target_pitch_deg"].get<double>(), 0.0);
    EXPECT_LT(std::fabs(tr.back()["pitch_deg"].get<double>()), 5.0); // on its way (or there)
}

// Flock of Birds end to end: adaptor <-> pty <-> emulator, against the
// head-model truth; the VRPN, VR Juggler and OpenTracker init sequences sent
// raw; error codes; point mode; every record format; faults.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>

#include <cmath>

#include "e2e_util.h"
#include "fob/codec.h"
#include "fob_emulator.h"
#include "serial_port.h"

using namespace fovea;
using namespace fovea::test;

namespace {

sim::FobEmuOptions emu(const std::string& link, int birds = 1) {
    sim::FobEmuOptions o;
    o.serial.link = link;
    o.serial.baud = 115200;
    o.serial.rate_hz = 100;
    o.birds = birds;
    return o;
}

std::unique_ptr<Adaptor> adaptor(const std::string& link, const std::string& extra = "") {
    return sim::make_adaptor(fmt::format("{{driver=\"fob\", path=\"{}\", baud=115200, boot_ms=0, rts_ms=0, "
                                         "autoconfig_ms=20, timeout_ms=300{}}}",
                                         link, extra));
}

// Position within quantisation (36"/8192 per LSB of the 14-bit word), and
// the orientation quaternion within a few LSBs.
// mirror: the unit reports -p (its hemisphere is the other half, §1.8).
void check_poses(const std::vector<fovea_head_pose>& got, const std::vector<nlohmann::json>& truth, double fs_in,
                 bool check_q, bool mirror = false) {
    ASSERT_FALSE(got.empty());
    size_t ti = 0, matched = 0;
    for (const auto& p : got) {
        bool found = false;
        for (; ti < truth.size() && !found; ++ti) {
            const auto& t = truth[ti];
            if (t["bird"].get<uint32_t>() != p.sensor) continue;
            bool ok = true;
            for (int i = 0; i < 3; ++i)
                ok = ok && std::abs(p.position_m[i] - (mirror ? -1 : 1) * t["pos_in"][i].get<double>() * 0.0254) <
                               fs_in / 8192 * 0.0254 + 1e-4;
            if (check_q)
                for (int i = 0; i < 4; ++i) ok = ok && std::abs(p.orientation[i] - t["q"][i].get<double>()) < 8.0 / 32768 + 1e-4;
            found = ok;
        }
        if (!found) {
            ADD_FAILURE() << "pose matches no truth record: " << sim::pose_json(p);
            return;
        }
        ++matched;
    }
    EXPECT_EQ(matched, got.size());
}

} // namespace

TEST(FobE2E, GroupModeTwoBirdsPositionQuaternionMatchesTruth) {
    std::string link = unique_path("fob");
    auto o = emu(link, 2);
    o.serial.truth_path = link + ".truth";
    sim::FobEmulator e(o);
    e.start();
    Running r(adaptor(link, ", birds=2, format=\"position/quaternion\", hemisphere=\"lower\""));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(1000);
    b.finish();
    r.finish();
    auto truth = read_jsonl(o.serial.truth_path);
    check_poses(r.poses, truth, 36, true);
    size_t s1 = 0, s2 = 0;
    for (auto& p : r.poses) (p.sensor == 1 ? s1 : s2)++;
    EXPECT_GT(s1, 60u);
    EXPECT_GT(s2, 60u);
    EXPECT_EQ(e.examine(1, fovea::fob::param::HemisphereP), (std::vector<uint8_t>{0x0C, 0x00}));
    // Stamped at the first byte; the constant lag is published.
    EXPECT_EQ(r.a->capabilities().lag_ns, 7'500'000);
    unlink(o.serial.truth_path.c_str());
}

// The head sits at x = 12", z = 6" from the transmitter (y sways about 0):
// forward and lower are its halves, aft and upper mirror every position, as
// a real unit set to the wrong hemisphere does; orientation is unaffected.
TEST(FobE2E, HemisphereIsAppliedToTheReportedPositions) {
    for (auto [hemi, mirror] : {std::pair{"forward", false}, {"aft", true}, {"upper", true}, {"lower", false}}) {
        SCOPED_TRACE(hemi);
        std::string link = unique_path("fob");
        auto o = emu(link, 1);
        o.serial.truth_path = link + ".truth";
        sim::FobEmulator e(o);
        e.start();
        Running r(adaptor(link, fmt::format(", format=\"position/quaternion\", hemisphere=\"{}\"", hemi)));
        Background b([&](std::atomic<bool>& s) { e.run(s); });
        sleep_ms(500);
        b.finish();
        r.finish();
        auto truth = read_jsonl(o.serial.truth_path);
        EXPECT_GT(r.poses.size(), 10u);
        check_poses(r.poses, truth, 36, true, mirror);
        for (auto& p : r.poses) EXPECT_EQ(p.position_m[0] > 0, !mirror) << sim::pose_json(p);
        unlink(o.serial.truth_path.c_str());
    }
}

// EXAMINE #6 with #2 gives the measurement rate by VRPN's formula (§1.6);
// the emulator's answer must decode to the rate it streams at.
TEST(FobE2E, MeasurementRateExamineDecodesToTheStreamingRate) {
    for (double rate : {20.0, 86.1, 100.0, 112.9, 144.0}) {
        auto o = emu(unique_path("fob"));
        o.serial.rate_hz = rate;
        sim::FobEmulator e(o);
        auto w = [](const std::vector<uint8_t>& b) { return uint16_t(b.at(0) | (b.at(1) << 8)); };
        uint16_t count = w(e.examine(1, fob::param::MeasurementRateCount));
        int crystal = w(e.examine(1, fob::param::CrystalSpeed));
        EXPECT_NEAR(fob::measurement_rate_hz(count, crystal), rate, 0.02) << "count " << count;
    }
}

TEST(FobE2E, EveryRecordFormatDecodesAgainstTruth) {
    for (const char* f : {"position", "angles", "matrix", "position/angles", "position/matrix", "quaternion"}) {
        std::string link = unique_path("fobfmt");
        auto o = emu(link);
        o.serial.truth_path = link + ".truth";
        sim::FobEmulator e(o);
        e.start();
        Running r(adaptor(link, fmt::format(", format=\"{}\", scale_in=72", f)));
        Background b([&](std::atomic<bool>& s) { e.run(s); });
        sleep_ms(600);
        b.finish();
        r.finish();
        SCOPED_TRACE(f);
        auto truth = read_jsonl(o.serial.truth_path);
        ASSERT_GT(r.poses.size(), 10u);
        fob::Format fm;
        fob::format_from_name(f, &fm);
        if (fob::has_position(fm)) check_poses(r.poses, truth, 72, false);
        if (fm != fob::Format::Position) {
            // Orientation from angles/matrix/quaternion: compare up to sign.
            const auto& p = r.poses.back();
            double best = 1e9;
            for (auto& t : truth) {
                double d = 0, dn = 0;
                for (int i = 0; i < 4; ++i)
                    d += std::pow(p.orientation[i] - t["q"][i].get<double>(), 2),
                        dn += std::pow(p.orientation[i] + t["q"][i].get<double>(), 2);
                best = std::min({best, d, dn});
            }
            EXPECT_LT(best, 1e-5);
        }
        unlink(o.serial.truth_path.c_str());
    }
}

TEST(FobE2E, PointModePolls) {
    std::string link = unique_path("fobpt");
    sim::FobEmulator e(emu(link));
    e.start();
    Running r(adaptor(link, ", mode=\"point\", rate_hz=50"));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(700);
    b.finish();
    r.finish();
    EXPECT_GT(r.poses.size(), 15u);
    EXPECT_LT(r.poses.size(), 45u);
    EXPECT_TRUE(r.has_status("point mode"));
}

TEST(FobE2E, NonFatalErrorCodeIsSurfacedInStatus) {
    std::string link = unique_path("foberr");
    auto o = emu(link);
    o.serial.faults.error_code = 32; // receiver saturated
    sim::FobEmulator e(o);
    e.start();
    Running r(adaptor(link));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(500);
    b.finish();
    r.finish();
    EXPECT_TRUE(r.has_status("\"code\":32")) << "status must carry the device error code";
    EXPECT_TRUE(r.has_status("receiver saturated"));
}

TEST(FobE2E, FatalErrorCodeFailsOpenWithTheCode) {
    std::string link = unique_path("fobfatal");
    auto o = emu(link);
    o.serial.faults.error_code = 4; // transmitter EEPROM corrupt
    sim::FobEmulator e(o);
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    auto a = adaptor(link);
    try {
        a->open();
        FAIL() << "open() must throw";
    } catch (const DeviceError& ex) {
        EXPECT_EQ(ex.code(), 4u);
        EXPECT_NE(std::string(ex.what()).find("transmitter EEPROM"), std::string::npos) << ex.what();
    }
}

TEST(FobE2E, DisconnectStallAndWrongBaud) {
    {
        std::string link = unique_path("fobdisc");
        auto o = emu(link);
        o.serial.faults.disconnect_at_s = 0.3;
        o.serial.faults.reconnect_ms = 300;
        sim::FobEmulator e(o);
        e.start();
        Running r(adaptor(link));
        Background b([&](std::atomic<bool>& s) { e.run(s); });
        sleep_ms(1300);
        size_t n = r.sink.poses();
        sleep_ms(200);
        b.finish();
        r.finish();
        EXPECT_GE(r.lost_events(), 1u);
        EXPECT_GT(r.sink.poses(), n) << "resumed after reconnect (the emulator power-cycled: re-init)";
    }
    {
        std::string link = unique_path("fobbaud");
        auto o = emu(link);
        o.serial.faults.wrong_baud = true;
        sim::FobEmulator e(o);
        e.start();
        Background b([&](std::atomic<bool>& s) { e.run(s); });
        auto a = adaptor(link);
        EXPECT_THROW(a->open(), DeviceError) << "garbled commands get no answer to EXAMINE";
    }
}

namespace {
// Writes host bytes to the emulator through the pty and collects its answer.
std::vector<uint8_t> talk(SerialPort& p, std::vector<uint8_t> cmd, size_t want, int timeout_ms = 500) {
    p.write(cmd);
    std::vector<uint8_t> out;
    int64_t end = mono_ns() + int64_t(timeout_ms) * 1000000;
    uint8_t buf[256];
    while (out.size() < want && mono_ns() < end) {
        size_t n = p.read(buf, 20, nullptr);
        out.insert(out.end(), buf, buf + n);
    }
    return out;
}

// Sends cmd and returns its reply_len-byte answer, past the stream records
// (rec_len bytes, the first with the phase bit set) sent before the unit
// read cmd, and past the rest of a record already partly read (skip bytes).
// An answer's first byte never has the phase bit.
std::vector<uint8_t> reply_after_records(SerialPort& p, std::vector<uint8_t> cmd, size_t reply_len, size_t rec_len,
                                         size_t skip) {
    p.write(cmd);
    std::vector<uint8_t> in;
    size_t at = skip; // start of the next record or of the answer
    int64_t end = mono_ns() + 3'000'000'000;
    uint8_t buf[256];
    while (mono_ns() < end) {
        while (at < in.size() && (in[at] & 0x80) && in.size() >= at + rec_len) at += rec_len;
        if (at < in.size() && !(in[at] & 0x80) && in.size() >= at + reply_len)
            return {in.begin() + long(at), in.begin() + long(at + reply_len)};
        size_t n = p.read(buf, 20, nullptr);
        in.insert(in.end(), buf, buf + n);
    }
    return {};
}
} // namespace

TEST(FobE2E, VrpnVrjAndOpenTrackerInitSequencesWork) {
    std::string link = unique_path("fobinit");
    sim::FobEmulator e(emu(link, 2));
    e.start();
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    SerialSettings ss;
    SerialPort p(link, ss);
    EXPECT_FALSE(p.set_rts(true)) << "a pty has no RTS: the adaptor must tolerate the refusal";
    // VRPN: B, P 32 N, P 23 01, per bird ] and L, O 24 (14 bytes), O 02 O 06 (4 bytes), @.
    // 'B' answers one point record of the master bird (power-up format, no
    // group byte yet); the rest answer nothing.
    auto point = talk(p, {'B', 'P', 0x32, 2, 'P', 0x23, 1, 0xF1, ']', 0xF1, 'L', 0x0C, 0, 0xF2, ']', 0xF2, 'L', 0x0C, 0},
                      fob::Layout{fob::Format::PosAngles, false, false}.bytes(), 3000);
    ASSERT_EQ(point.size(), 12u);
    EXPECT_EQ(point[0] & 0x80, 0x80) << "a record starts with the phase bit";
    auto st = talk(p, {'O', 0x24}, 14);
    ASSERT_EQ(st.size(), 14u);
    EXPECT_EQ(st[0] & 0xC0, 0xC0);
    EXPECT_EQ(st[1] & 0xC0, 0xC0);
    EXPECT_EQ(talk(p, {'O', 0x02, 'O', 0x06}, 4).size(), 4u);
    auto rec = talk(p, {'@'}, 60);
    fob::Decoder d(fob::Layout{fob::Format::PosQuat, true, false});
    int n = 0;
    d.feed(rec, 0, [&](const fob::Record& r) { n += r.addr == 1 || r.addr == 2; });
    EXPECT_GE(n, 2);
    // VR Juggler: '?' stops streaming [S]; reads O 01, O 0F, O 13, O 15, O 24.
    const size_t rec_len = fob::Layout{fob::Format::PosQuat, true, false}.bytes(); // the stream began at a record
    EXPECT_EQ(reply_after_records(p, {'?', 'O', 0x01}, 2, rec_len, (rec_len - rec.size() % rec_len) % rec_len),
              (std::vector<uint8_t>{3, 67}));
    auto model = talk(p, {'O', 0x0F}, 10);
    EXPECT_EQ(std::string(model.begin(), model.end()), "6DFOB     ");
    EXPECT_EQ(talk(p, {'O', 0x13}, 1).size(), 1u);
    EXPECT_EQ(talk(p, {'O', 0x15}, 1).size(), 1u);
    // OpenTracker: FBB reset '/', P 23 00, P 32 N, per bird ], scale P 03 00 01 (MSB form), O 0A.
    talk(p, {'/', 'P', 0x23, 0, 'P', 0x32, 2, 0xF1, ']', 0xF2, ']', 'P', 0x03, 0x00, 0x01}, 0, 50);
    EXPECT_EQ(talk(p, {'O', 0x0A}, 1), (std::vector<uint8_t>{0}));
    EXPECT_EQ(talk(p, {'O', 0x03}, 2), (std::vector<uint8_t>{1, 0})) << "72\" selected by OT's MSB form";
    // An invalid command sets error 6.
    talk(p, {0x01}, 0, 30);
    EXPECT_EQ(talk(p, {'O', 0x0A}, 1), (std::vector<uint8_t>{6}));
}

TEST(FobE2E, FourteenBirdsInGroupModeShareTheWire) {
    // 14 x 15 bytes per cycle at 115200 baud is 18 ms of wire time: the
    // flock runs slower than 100 Hz, but every bird's records arrive.
    std::string link = unique_path("fob14");
    sim::FobEmulator e(emu(link, 14));
    e.start();
    Running r(adaptor(link, ", birds=14"));
    Background b([&](std::atomic<bool>& s) { e.run(s); });
    sleep_ms(900);
    b.finish();
    r.finish();
    int per[15] = {};
    for (auto& p : r.poses)
        if (p.sensor >= 1 && p.sensor <= 14) ++per[p.sensor];
    for (int a = 1; a <= 14; ++a) EXPECT_GT(per[a], 3) << "bird " << a;
}

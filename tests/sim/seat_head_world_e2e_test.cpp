// head.world end to end: a real fovead owns an emulated Flock (pty) whose
// transmitter rides an emulated Modbus TCP seat. The seat is commanded to
// 30 deg pitch, then 30 deg roll; once it rests there (the emulator's
// measured attitude in seat.state), every head.world record is the Flock's
// pose of the same instant carried by the seat: turned by the seat's
// attitude, its position turned about the configured pivot.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>

#include "daemon_process.h"
#include "e2e_util.h"
#include "fob_emulator.h"
#include "fovea/fovea.hpp"
#include "fovea_seat.h"
#include "seat_modbus_emulator.h"

using namespace fovea;
using namespace fovea::test;

namespace {

using Vec = std::array<double, 3>;
constexpr double kRad = M_PI / 180;

Vec by_quat(const float q[4], const Vec& v) { // v + 2w(u x v) + 2u x (u x v)
    const Vec u{q[1], q[2], q[3]};
    auto cross = [](const Vec& a, const Vec& b) {
        return Vec{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    };
    const Vec t = cross(u, v), tt = cross(u, t);
    return {v[0] + 2 * (q[0] * t[0] + tt[0]), v[1] + 2 * (q[0] * t[1] + tt[1]), v[2] + 2 * (q[0] * t[2] + tt[2])};
}
// The seat's rotation (pitch about +x, then roll about -z), as matrices.
Vec seat_rot(const Vec& v, double pitch, double roll) {
    const double cr = std::cos(roll * kRad), sr = std::sin(roll * kRad);
    const Vec r{cr * v[0] + sr * v[1], -sr * v[0] + cr * v[1], v[2]};
    const double cp = std::cos(pitch * kRad), sp = std::sin(pitch * kRad);
    return {r[0], cp * r[1] - sp * r[2], sp * r[1] + cp * r[2]};
}
double angle_deg(const Vec& a, const Vec& b) {
    const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double n = std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
    return std::acos(std::clamp(d / n, -1.0, 1.0)) / kRad;
}
// The rotation angle taking orientation a to b (frame-free).
double relative_angle_deg(const float a[4], const float b[4]) {
    const double dot = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3];
    return 2 * std::acos(std::min(1.0, std::fabs(dot))) / kRad;
}

constexpr double kPivot[3] = {0.0, -0.6, 0.1};

std::string config(const std::string& fob_link, int seat_port) {
    return fmt::format(R"([udp]
enabled = false

[vergence]
transmitter = "seat"
seat_pivot_m = [0.0, -0.6, 0.1]

[[device]]
name = "head"
driver = "fob"
path = "{}"
baud = 115200
boot_ms = 0
rts_ms = 0
timeout_ms = 300

[[device]]
name = "seat"
driver = "seat_modbus"
transport = "tcp"
host = "127.0.0.1"
port = {}
rate_hz = 100
timeout_ms = 200

[device.seat]
pitch_max_deg = 35
roll_max_deg = 35
pitch_rate_dps = 60
roll_rate_dps = 60
pitch_accel_dps2 = 300
roll_accel_dps2 = 300
watchdog_ms = 2000
)",
                       fob_link, seat_port);
}

struct Rig {
    std::string fl = unique_path("hw-fob");
    sim::FobEmulator fob{[this] {
        sim::FobEmuOptions o;
        o.serial.link = fl;
        o.serial.baud = 115200;
        o.serial.rate_hz = 100;
        return o;
    }()};
    sim::SeatModbusEmulator seat{[] {
        sim::SeatModbusEmuOptions o;
        o.tcp = true;
        o.seat.truth_path = unique_path("hw-seat") + ".truth.jsonl";
        return o;
    }()};
    bool started = (fob.start(), seat.start(), true);
    Background bf{[this](std::atomic<bool>& s) { fob.run(s); }};
    Background bs{[this](std::atomic<bool>& s) { seat.run(s); }};
    DaemonProcess d{config(fl, seat.port())};
    fovea::Client c{d.runtime()};
    uint32_t world = c.stream("head.world"), state = c.stream("seat.state");
    fovea::Reader<fovea_head_pose> wr = (c.subscribe(world), c.reader<fovea_head_pose>(world));
    fovea::Reader<fovea_head_pose> hr = c.reader<fovea_head_pose>(FOVEA_STREAM_HEAD_POSE);
    fovea::Reader<fovea_seat_state> sr = c.reader<fovea_seat_state>(state);
    fovea::Commander cmd{d.runtime()};
    std::multimap<int64_t, fovea_head_pose> heads; // by t_host_ns: records decoded from one read share it

    // Holds the lease and the target until the seat rests there (measured).
    fovea_seat_state settle(double pitch, double roll) {
        std::vector<fovea_seat_state> buf(256);
        fovea_seat_state last{};
        int still = 0;
        for (int64_t end = mono_ns() + 6'000'000'000; mono_ns() < end;) {
            cmd.move("seat", pitch, roll);
            for (const auto& s : sr.read_new(buf)) {
                last = s;
                const bool there = std::fabs(s.pitch_deg - pitch) < 0.25 && std::fabs(s.roll_deg - roll) < 0.25 &&
                                   std::fabs(s.pitch_rate_dps) < 0.5 && std::fabs(s.roll_rate_dps) < 0.5;
                still = there ? still + 1 : 0;
            }
            if (still >= 20) return last;
            sleep_ms(20);
        }
        ADD_FAILURE() << "the seat did not settle at " << pitch << ", " << roll << " (at " << last.pitch_deg << ", "
                      << last.roll_deg << ")";
        return last;
    }
    // World records of the next 300 ms, each with the head pose of its instant.
    std::vector<std::pair<std::vector<fovea_head_pose>, fovea_head_pose>> pairs() {
        std::vector<fovea_head_pose> buf(512);
        wr.read_new(buf); // drop what came while the seat moved
        std::vector<fovea_head_pose> worlds;
        for (int64_t end = mono_ns() + 300'000'000; mono_ns() < end; sleep_ms(20)) {
            cmd.acquire("seat");
            for (const auto& p : hr.read_new(buf)) heads.emplace(p.h.t_host_ns, p);
            for (const auto& w : wr.read_new(buf)) worlds.push_back(w);
        }
        for (const auto& p : hr.read_new(buf)) heads.emplace(p.h.t_host_ns, p);
        std::vector<std::pair<std::vector<fovea_head_pose>, fovea_head_pose>> out;
        for (const auto& w : worlds) {
            std::vector<fovea_head_pose> same;
            for (auto [it, end] = heads.equal_range(w.h.t_host_ns); it != end; ++it) same.push_back(it->second);
            if (!same.empty()) out.emplace_back(std::move(same), w);
        }
        return out;
    }
};

// How far w is from head pose h carried by the seat: the largest axis error
// (deg) and position error (m).
std::pair<double, double> carried_error(const fovea_head_pose& h, const fovea_head_pose& w, double pitch, double roll) {
    double ang = 0, pos = 0;
    for (const Vec& axis : {Vec{0, 0, -1}, Vec{1, 0, 0}, Vec{0, 1, 0}})
        ang = std::max(ang, angle_deg(by_quat(w.orientation, axis), seat_rot(by_quat(h.orientation, axis), pitch, roll)));
    const Vec rel{h.position_m[0] - kPivot[0], h.position_m[1] - kPivot[1], h.position_m[2] - kPivot[2]};
    const Vec want = seat_rot(rel, pitch, roll);
    for (int i = 0; i < 3; ++i) pos = std::max(pos, std::fabs(w.position_m[i] - (want[size_t(i)] + kPivot[i])));
    return {ang, pos};
}

void expect_carried(const std::vector<std::pair<std::vector<fovea_head_pose>, fovea_head_pose>>& ps, double pitch,
                    double roll) {
    ASSERT_GE(ps.size(), 10u) << "head.world records matched to head poses";
    for (const auto& [hs, w] : ps) {
        ASSERT_TRUE(w.h.flags & FOVEA_POSE_SEAT) << "composed with the seat";
        // The head pose of its instant: among those read at the same time, the one it was made from.
        const fovea_head_pose* best = nullptr;
        double best_err = 1e9;
        for (const fovea_head_pose& h : hs) {
            auto [a, p] = carried_error(h, w, pitch, roll);
            if (a + 100 * p < best_err) best_err = a + 100 * p, best = &h;
        }
        const fovea_head_pose& h = *best;
        EXPECT_EQ(w.h.flags & (FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION),
                  h.h.flags & (FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION));
        EXPECT_NEAR(relative_angle_deg(h.orientation, w.orientation), std::hypot(pitch, roll), 0.5)
            << "the world head turned as far as the seat";
        auto [a, p] = carried_error(h, w, pitch, roll);
        EXPECT_LT(a, 0.5) << "each head axis turned by the seat's rotation";
        EXPECT_LT(p, 0.01) << "the position turned about the pivot";
    }
}

} // namespace

TEST(SeatHeadWorld, TheSeatTiltsThirtyDegreesAndTheWorldHeadPoseTurnsWithIt) {
    Rig r;
    const fovea_seat_state p = r.settle(30, 0);
    expect_carried(r.pairs(), p.pitch_deg, p.roll_deg);
    const fovea_seat_state q = r.settle(0, 30);
    expect_carried(r.pairs(), q.pitch_deg, q.roll_deg);
}

// head.world: a head source's pose in the room. With the tracker's
// transmitter on the motion seat the node composes the seat's newest
// attitude (a declared side input); in the room it passes the pose through.
// Expected values are computed here from plain rotation matrices, not from
// the daemon's quaternion code.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "config.h"
#include "fovea_ring.h"
#include "fovea_seat.h"
#include "graph/head_world_node.h"
#include "graph/stage_graph.h"
#include "segment.h"

using namespace fovea;

namespace {

using Vec = std::array<double, 3>;
constexpr double kRad = M_PI / 180; // per degree

struct TempRuntime {
    std::string path = (std::filesystem::temp_directory_path() / ("fovea-headworld-" + std::to_string(getpid()))).string();
    TempRuntime() { std::filesystem::create_directories(path); }
    ~TempRuntime() { std::filesystem::remove_all(path); }
};

// Right-handed rotations of a vector: about +x (pitch nose up) and about -z
// (roll right side down), in the head frame x right, y up, z back.
Vec pitch_by(const Vec& v, double deg) {
    const double c = std::cos(deg * kRad), s = std::sin(deg * kRad);
    return {v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]};
}
Vec roll_by(const Vec& v, double deg) {
    const double c = std::cos(deg * kRad), s = std::sin(deg * kRad);
    return {c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]};
}
// A vector rotated by a unit quaternion w, x, y, z (v + 2w(u x v) + 2u x (u x v)).
Vec by_quat(const float q[4], const Vec& v) {
    const Vec u{q[1], q[2], q[3]};
    auto cross = [](const Vec& a, const Vec& b) {
        return Vec{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    };
    const Vec t = cross(u, v), tt = cross(u, t);
    return {v[0] + 2 * (q[0] * t[0] + tt[0]), v[1] + 2 * (q[0] * t[1] + tt[1]), v[2] + 2 * (q[0] * t[2] + tt[2])};
}
double angle_deg(const Vec& a, const Vec& b) {
    const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double n = std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
    return std::acos(std::clamp(d / n, -1.0, 1.0)) / kRad;
}
void expect_near(const Vec& got, const Vec& want, double tol, const char* what) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tol) << what << " [" << i << "]";
}

const Vec kPivot{0, -0.5, 0.1};     // the seat turns 0.5 m below the transmitter, 0.1 m behind it
const Vec kHeadPos{0.05, 0.1, 0.2}; // the head, still relative to the seat
const Vec kForward{0, 0, -1}, kUp{0, 1, 0}, kRight{1, 0, 0};

struct Rig {
    TempRuntime rt;
    DaemonConfig cfg;
    std::unique_ptr<Segment> seg;
    std::unique_ptr<StageGraph> g;
    StreamId seat = 0, world = 0;
    int64_t t = 1'000'000'000;
    // The head's own orientation relative to the seat (w, x, y, z).
    float head_q[4] = {1, 0, 0, 0};

    explicit Rig(bool on_seat) {
        cfg.vergence.transmitter = on_seat ? "seat" : "room";
        for (int i = 0; i < 3; ++i) cfg.vergence.seat_pivot_m[i] = kPivot[size_t(i)];
        auto streams = classic_streams();
        streams.push_back({"seat.state", FOVEA_REC_SEAT_STATE, sizeof(fovea_seat_state), 64});
        seat = StreamId(streams.size() - 1);
        streams.push_back({"head.world", FOVEA_REC_HEAD_WORLD, sizeof(fovea_head_pose), 64});
        world = StreamId(streams.size() - 1);
        seg = std::make_unique<Segment>(rt.path, streams);
        g = std::make_unique<StageGraph>(*seg);
        g->add_source(FOVEA_STREAM_HEAD_POSE);
        g->add_source(seat);
        g->add(std::make_unique<HeadWorldNode>(cfg, *seg, FOVEA_STREAM_HEAD_POSE, world, "head_world",
                                               on_seat ? seat : kNoStream));
        g->seal();
    }
    void seat_at(float pitch, float roll, int64_t at, bool measured = true) {
        fovea_seat_state s{};
        s.h.t_host_ns = at;
        s.pitch_deg = measured ? pitch : NAN;
        s.roll_deg = measured ? roll : NAN;
        s.cmd_pitch_deg = measured ? 0 : pitch; // a transport without feedback: the setpoint stands in
        s.cmd_roll_deg = measured ? 0 : roll;
        seg->publish(seat, &s);
    }
    fovea_head_pose head() {
        fovea_head_pose p{};
        p.h.flags = FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION;
        p.h.t_host_ns = t += 10'000'000;
        p.h.device_id = 3;
        p.sensor = 2;
        for (int i = 0; i < 3; ++i) p.position_m[i] = float(kHeadPos[size_t(i)]);
        for (int i = 0; i < 4; ++i) p.orientation[i] = head_q[i];
        seg->publish(FOVEA_STREAM_HEAD_POSE, &p);
        g->feed(FOVEA_STREAM_HEAD_POSE, &p);
        return p;
    }
    uint64_t world_count() const { return seg->stream(world).write_seq; }
    fovea_head_pose newest_world() const {
        const fovea_stream_desc& d = seg->stream(world);
        fovea_head_pose out{};
        EXPECT_GT(d.write_seq, 0u);
        EXPECT_EQ(fovea_ring_read(seg->base(), &d, d.write_seq - 1, &out, sizeof out), FOVEA_RING_OK);
        return out;
    }
};

Vec pos(const fovea_head_pose& p) { return {p.position_m[0], p.position_m[1], p.position_m[2]}; }
Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec add(const Vec& a, const Vec& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }

} // namespace

TEST(HeadWorld, SeatPitchedThirtyDegreesTurnsTheWorldHeadThirtyAboutThePivot) {
    Rig r(true);
    r.g->set_demand(r.world, +1);
    r.seat_at(0, 0, r.t);
    const fovea_head_pose p0 = r.head();
    fovea_head_pose w0 = r.newest_world();
    expect_near(pos(w0), kHeadPos, 1e-6, "seat at neutral: world position = measured");
    expect_near(by_quat(w0.orientation, kForward), kForward, 1e-6, "seat at neutral: world orientation = measured");
    EXPECT_EQ(w0.h.flags, FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION | FOVEA_POSE_SEAT);
    EXPECT_EQ(w0.h.device_id, p0.h.device_id);
    EXPECT_EQ(w0.h.t_host_ns, p0.h.t_host_ns);
    EXPECT_EQ(w0.sensor, 2u);

    r.seat_at(30, 0, r.t); // nose up, the head still relative to the seat
    r.head();
    const fovea_head_pose w30 = r.newest_world();
    const Vec fwd = by_quat(w30.orientation, kForward);
    EXPECT_NEAR(angle_deg(fwd, kForward), 30, 1e-4) << "the world head orientation turns 30 deg";
    expect_near(fwd, pitch_by(kForward, 30), 1e-5, "forward turns about +x: nose up");
    EXPECT_GT(fwd[1], 0.49) << "looking up by sin 30";
    expect_near(by_quat(w30.orientation, kRight), kRight, 1e-5, "a pitch leaves the right axis");
    expect_near(pos(w30), add(pitch_by(sub(kHeadPos, kPivot), 30), kPivot), 1e-5, "position turns about the pivot");
    EXPECT_NEAR(std::hypot(pos(w30)[1] - kPivot[1], pos(w30)[2] - kPivot[2]),
                std::hypot(kHeadPos[1] - kPivot[1], kHeadPos[2] - kPivot[2]), 1e-5)
        << "the head keeps its distance from the pivot";
}

TEST(HeadWorld, SeatRolledThirtyDegreesTurnsTheWorldHeadThirtyAboutTheForwardAxis) {
    Rig r(true);
    r.g->set_demand(r.world, +1);
    r.seat_at(0, 30, r.t + 10'000'000); // right side down
    r.head();
    const fovea_head_pose w = r.newest_world();
    const Vec up = by_quat(w.orientation, kUp);
    EXPECT_NEAR(angle_deg(up, kUp), 30, 1e-4);
    expect_near(up, roll_by(kUp, 30), 1e-5, "up leans to the right");
    EXPECT_GT(up[0], 0.49) << "right side down: the head's up points right";
    expect_near(by_quat(w.orientation, kForward), kForward, 1e-5, "a roll leaves the forward axis");
    expect_near(pos(w), add(roll_by(sub(kHeadPos, kPivot), 30), kPivot), 1e-5, "position turns about the pivot");
}

TEST(HeadWorld, ComposesTheSeatOutsideTheHeadsOwnOrientation) {
    // World = seat * head: the head yawed 90 deg left on a seat pitched 20
    // deg; the head's forward (the seat's left) is untouched by the pitch,
    // its right (the seat's forward) rises.
    Rig r(true);
    r.g->set_demand(r.world, +1);
    const double h = 45 * kRad; // half of 90 deg about +y
    r.head_q[0] = float(std::cos(h)), r.head_q[2] = float(std::sin(h));
    r.seat_at(20, 0, r.t + 10'000'000);
    r.head();
    const fovea_head_pose w = r.newest_world();
    const Vec head_fwd = by_quat(r.head_q, kForward), head_right = by_quat(r.head_q, kRight);
    expect_near(head_fwd, Vec{-1, 0, 0}, 1e-6, "test set-up: the head looks left");
    expect_near(by_quat(w.orientation, kForward), pitch_by(head_fwd, 20), 1e-5, "forward");
    expect_near(by_quat(w.orientation, kRight), pitch_by(head_right, 20), 1e-5, "right");
}

TEST(HeadWorld, CommandedAttitudeStandsInWithoutFeedback) {
    Rig r(true);
    r.g->set_demand(r.world, +1);
    r.seat_at(30, 0, r.t + 10'000'000, /*measured=*/false);
    r.head();
    EXPECT_NEAR(angle_deg(by_quat(r.newest_world().orientation, kForward), kForward), 30, 1e-4);
}

TEST(HeadWorld, UnknownSeatAttitudeLeavesTheWorldPoseUnset) {
    Rig r(true);
    r.g->set_demand(r.world, +1);
    r.head(); // no seat record at all
    fovea_head_pose w = r.newest_world();
    EXPECT_EQ(w.h.flags & (FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION | FOVEA_POSE_SEAT), 0u);
    EXPECT_TRUE(std::isnan(w.position_m[0]) && std::isnan(w.orientation[0]));
    r.seat_at(30, 0, r.t - 300'000'000); // older than 200 ms at the next pose
    r.head();
    w = r.newest_world();
    EXPECT_EQ(w.h.flags & (FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION), 0u) << "a stale seat is not guessed";
    r.seat_at(30, 0, r.t);
    r.head();
    EXPECT_EQ(r.newest_world().h.flags & FOVEA_POSE_SEAT, FOVEA_POSE_SEAT) << "a fresh seat record: composed again";
    EXPECT_EQ(r.world_count(), 3u) << "one world record per head record";
}

TEST(HeadWorld, TransmitterInTheRoomPassesThePoseThrough) {
    Rig r(false);
    r.g->set_demand(r.world, +1);
    r.head_q[0] = 0.8f, r.head_q[1] = 0.6f;
    r.seat_at(30, 10, r.t + 10'000'000);
    const fovea_head_pose p = r.head();
    const fovea_head_pose w = r.newest_world();
    EXPECT_EQ(std::memcmp(&p.position_m, &w.position_m, sizeof p.position_m), 0);
    EXPECT_EQ(std::memcmp(&p.orientation, &w.orientation, sizeof p.orientation), 0);
    EXPECT_EQ(w.h.flags, p.h.flags) << "no FOVEA_POSE_SEAT";
    EXPECT_EQ(w.h.type, FOVEA_REC_HEAD_WORLD);
    EXPECT_TRUE(r.g->describe()[0]["side_inputs"].empty()) << r.g->describe().dump();
}

TEST(HeadWorld, RunsOnlyWhileSomeoneNeedsIt) {
    Rig r(true);
    r.seat_at(0, 0, r.t);
    r.head();
    EXPECT_EQ(r.world_count(), 0u) << "nobody subscribed: nothing computed";
    r.g->set_demand(r.world, +1);
    r.head();
    EXPECT_EQ(r.world_count(), 1u);
    r.g->set_demand(r.world, -1);
    r.head();
    EXPECT_EQ(r.world_count(), 1u);
}

// Gaze on a moving seat: with the head tracker's transmitter on the seat,
// the 3D gaze node composes the seat's attitude (a declared side input) into
// the world transform. The seat tilts 30 deg with the head still relative to
// it: the world gaze ray turns 30 deg, about the axis the seat turned about.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "config.h"
#include "fovea_ring.h"
#include "fovea_seat.h"
#include "foundation/vec.h"
#include "graph/gaze3d_node.h"
#include "graph/stage_graph.h"
#include "segment.h"

using namespace fovea;

namespace {

struct TempRuntime {
    std::string path = (std::filesystem::temp_directory_path() / ("fovea-seatgaze-" + std::to_string(getpid()))).string();
    TempRuntime() { std::filesystem::create_directories(path); }
    ~TempRuntime() { std::filesystem::remove_all(path); }
};

// Binocular gaze at a target in the head frame (x right, y up, z back).
fovea_gaze_sample gaze_at(const V3<double>& target, const ViewGeometry& g, int64_t t_ns) {
    fovea_gaze_sample s{};
    s.h.t_host_ns = t_ns;
    s.h.t_device_ns = FOVEA_TIME_NONE;
    for (int e = 0; e < 2; ++e) {
        const V3<double> eye{e == 0 ? -0.0315 : 0.0315, 0, 0};
        const V3<double> d = target - eye;
        const V3<double> p = eye + d * (-g.distance_m / d.z);
        s.eye[e].x_px = float(g.width_px / 2 + p.x * g.width_px / g.width_m);
        s.eye[e].y_px = float(g.height_px / 2 - p.y * g.height_px / g.height_m);
        s.eye[e].valid = FOVEA_EYE_GAZE;
    }
    return s;
}

double angle_deg(const V3<double>& a, const V3<double>& b) {
    return std::acos(std::clamp(glm::dot(a, b) / (glm::length(a) * glm::length(b)), -1.0, 1.0)) * 180 / kPi;
}

struct Rig {
    TempRuntime rt;
    DaemonConfig cfg;
    std::unique_ptr<Segment> seg;
    std::unique_ptr<StageGraph> g;
    StreamId seat = 0;
    int64_t t = 1'000'000'000;

    explicit Rig(bool on_seat) {
        cfg.vergence.method = "ray_midpoint";
        cfg.vergence.transmitter = on_seat ? "seat" : "room";
        cfg.vergence.seat_pivot_m[1] = -0.5; // the seat turns 0.5 m below the transmitter
        auto streams = classic_streams();
        streams.push_back({"seat.state", FOVEA_REC_SEAT_STATE, sizeof(fovea_seat_state), 64});
        seg = std::make_unique<Segment>(rt.path, streams);
        seat = StreamId(streams.size() - 1);
        g = std::make_unique<StageGraph>(*seg);
        g->add_source(FOVEA_STREAM_GAZE);
        g->add_source(FOVEA_STREAM_HEAD_POSE);
        g->add_source(seat);
        g->add(std::make_unique<Gaze3DNode>(cfg, *seg, FOVEA_STREAM_GAZE, FOVEA_STREAM_HEAD_POSE, FOVEA_STREAM_GAZE_3D,
                                            "vergence", 250, on_seat ? seat : kNoStream));
        g->seal();
        g->set_demand(FOVEA_STREAM_GAZE_3D, +1);
    }
    // The head sits still relative to the seat (and the transmitter on it).
    void head() {
        fovea_head_pose p{};
        p.h.flags = FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION;
        p.h.t_host_ns = t;
        p.position_m[1] = 0.1f;
        p.position_m[2] = 0.2f;
        p.orientation[0] = 1;
        seg->publish(FOVEA_STREAM_HEAD_POSE, &p);
    }
    void seat_at(float pitch, float roll) {
        fovea_seat_state s{};
        s.h.t_host_ns = t;
        s.pitch_deg = pitch;
        s.roll_deg = roll;
        seg->publish(seat, &s);
    }
    // World vergence point and the world eye position of one gaze sample.
    V3<double> world_ray() {
        head();
        for (int k = 0; k < 5; ++k) {
            fovea_gaze_sample s = gaze_at(V3<double>{0.0, 0.02, -0.8}, cfg.screen, t += 4'000'000);
            s.h.seq = seg->stream(FOVEA_STREAM_GAZE).write_seq;
            g->feed(FOVEA_STREAM_GAZE, &s);
        }
        const fovea_stream_desc& d = seg->stream(FOVEA_STREAM_GAZE_3D);
        fovea_gaze3d out{};
        EXPECT_EQ(fovea_ring_read(seg->base(), &d, d.write_seq - 1, &out, sizeof out), FOVEA_RING_OK);
        EXPECT_TRUE(out.h.flags & FOVEA_G3D_WORLD);
        world_point = {out.point_world[0], out.point_world[1], out.point_world[2]};
        return world_point;
    }
    V3<double> world_point{};
};

// The eye's world position: the head's, carried by the seat about its pivot.
V3<double> eye_world(double pitch_deg, double roll_deg) {
    const Quat<double> q = axis_angle(V3<double>{1, 0, 0}, pitch_deg * kPi / 180) *
                           axis_angle(V3<double>{0, 0, -1}, roll_deg * kPi / 180);
    const V3<double> pivot{0, -0.5, 0};
    return rotate(q, V3<double>{0, 0.1, 0.2} - pivot) + pivot;
}

} // namespace

TEST(SeatGaze, TiltingTheSeatThirtyDegreesTurnsTheWorldGazeRayThirty) {
    Rig r(true);
    ASSERT_EQ(r.g->describe()[0]["name"], "vergence");
    r.seat_at(0, 0);
    const V3<double> ray0 = r.world_ray() - eye_world(0, 0);
    r.seat_at(30, 0); // nose up
    const V3<double> ray_p = r.world_ray() - eye_world(30, 0);
    EXPECT_NEAR(angle_deg(ray0, ray_p), 30, 1e-3); // the ray is perpendicular to the pitch axis
    EXPECT_GT(ray_p.y, ray0.y) << "nose up lifts the gaze";
    EXPECT_NEAR(ray_p.x, ray0.x, 1e-6) << "a pitch keeps the ray in its vertical plane";
    r.seat_at(0, 30); // right side down
    const V3<double> ray_r = r.world_ray() - eye_world(0, 30);
    // A roll turns the ray about the forward axis: its component across the
    // line of sight turns 30 deg, its forward component stays.
    EXPECT_NEAR(ray_r.z, ray0.z, 1e-3);
    const double a0 = std::atan2(ray0.y, ray0.x), ar = std::atan2(ray_r.y, ray_r.x);
    EXPECT_NEAR(std::remainder(a0 - ar, 2 * kPi) * 180 / kPi, 30, 1e-3);
}

TEST(SeatGaze, TransmitterInTheRoomIgnoresTheSeat) {
    Rig r(false);
    r.seat_at(0, 0);
    const V3<double> p0 = r.world_ray();
    r.seat_at(30, 10);
    const V3<double> p1 = r.world_ray();
    EXPECT_NEAR(glm::length(p1 - p0), 0, 1e-5);
}

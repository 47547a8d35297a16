// Head-coupled view (seed 001's HMD view driven by the head tracker).
//
// A head source gives the head pose relative to where the run started, in
// camera-local GL axes (x right, y up, z back; metres). The camera is
//   C = C_scene * seat * head,  P = P_scene + R_scene * seat * head_position
// where `seat` is the motion seat's attitude when the tracker rides on it.
// The seat is issue 9's: seat_attitude() is the seam and returns identity
// until a seat stream exists.
//
// Sources (--head):
//   none                  no coupling (default)
//   fixed:YAW,PITCH,ROLL  constant pose, degrees
//   script:FILE           lines "t_s yaw_deg pitch_deg roll_deg [x_m y_m z_m]",
//                         '#' comments, non-decreasing t, interpolated
//                         linearly (angles) and held after the last line
//   daemon                libfovea FOVEA_STREAM_HEAD_POSE; the first valid
//                         pose is the reference; the daemon's world frame is
//                         the Flock transmitter frame (x forward, y right,
//                         z down), mapped to GL axes
#pragma once

#include "camera.h"

#include <glm/glm.hpp>

#include <memory>
#include <string>
#include <vector>

namespace fovea::render {

struct HeadPose {
    glm::mat3 rotation{1.0f};   // head-frame vectors into the reference frame
    glm::vec3 position_m{0.0f}; // relative to the reference position
    bool valid = false;
};

// Yaw about +y (left turn positive), then pitch about +x (up), then roll about -z.
glm::mat3 head_rotation(double yaw_deg, double pitch_deg, double roll_deg);
// Yaw, pitch, roll (degrees) of a rotation built by head_rotation().
glm::vec3 head_angles_deg(const glm::mat3& r);

struct SeatAttitude {
    double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
};
// The seam for the motion seat (issue 9): the seat's attitude as a rotation
// in camera-local axes. Until a seat stream exists the viewer passes a zero
// attitude, which gives identity.
glm::mat3 seat_attitude(const SeatAttitude& s);

// Applies seat and head to the scene camera.
Camera couple_head(const Camera& scene, const HeadPose& head, const glm::mat3& seat);

// Left (-1) or right (+1) eye of a stereo pair: moved by ipd/2 along the
// camera's right axis, frustum sheared so that the plane at convergence_m
// has zero parallax.
Camera stereo_eye(const Camera& centre, int side, double ipd_m, double convergence_m);

class HeadSource {
public:
    virtual ~HeadSource() = default;
    virtual HeadPose poll(double t_s) = 0;
    virtual std::string describe() const = 0;
};

struct HeadScriptSample {
    double t_s;
    glm::vec3 angles_deg; // yaw, pitch, roll
    glm::vec3 position_m;
};

// Throws std::runtime_error "FILE:LINE: what" on bad input (at most 1,000,000 lines).
std::vector<HeadScriptSample> parse_head_script(const std::string& text, const std::string& name);
HeadPose sample_head_script(const std::vector<HeadScriptSample>& s, double t_s);

// spec: none | fixed:Y,P,R | script:FILE | daemon. Returns nullptr for none.
// runtime_dir: daemon's folder (empty: fovea_open's default).
std::unique_ptr<HeadSource> make_head_source(const std::string& spec, const std::string& runtime_dir = {});
std::unique_ptr<HeadSource> make_daemon_head_source(const std::string& runtime_dir = {}); // head_daemon.cpp

} // namespace fovea::render

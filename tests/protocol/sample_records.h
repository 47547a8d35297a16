// The records the vectors carry, standalone and inside data datagrams.
#pragma once

#include <cmath>
#include <cstdint>

#include "fovea_protocol.h"

namespace fovea::vectors {

inline fovea_record_header hdr(uint16_t type, uint16_t size, uint64_t seq) {
    fovea_record_header h{};
    h.type = type;
    h.size = size;
    h.device_id = 3;
    h.flags = 0;
    h.seq = seq;
    h.t_host_ns = 1234567890123;
    h.t_device_ns = 987654321;
    return h;
}

// Binocular gaze: the left eye valid with every field, the right eye in a blink.
inline fovea_gaze_sample gaze(uint16_t type) {
    fovea_gaze_sample g{};
    g.h = hdr(type, sizeof g, 42);
    g.eye[0] = {0.25f, 0.75f, 480.0f, 810.0f, 3.5f, {-31.5f, 2.25f, 650.0f}, 650.5f, {0.125f, -0.0625f},
                FOVEA_EYE_GAZE | FOVEA_EYE_PUPIL | FOVEA_EYE_POSITION | FOVEA_EYE_DISTANCE | FOVEA_EYE_RAW};
    g.eye[1] = {NAN, NAN, NAN, NAN, NAN, {NAN, NAN, NAN}, NAN, {NAN, NAN}, FOVEA_EYE_BLINK};
    g.source_seq = 100042;
    return g;
}

inline fovea_head_pose pose(uint64_t seq, float x) {
    fovea_head_pose p{};
    p.h = hdr(FOVEA_REC_HEAD_POSE, sizeof p, seq);
    p.h.flags = FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION;
    p.h.t_device_ns = FOVEA_TIME_NONE;
    p.position_m[0] = x;
    p.position_m[1] = 1.5f;
    p.position_m[2] = -0.25f;
    p.orientation[0] = 0.5f;
    p.orientation[1] = 0.5f;
    p.orientation[2] = -0.5f;
    p.orientation[3] = 0.5f;
    p.sensor = 1;
    return p;
}

} // namespace fovea::vectors

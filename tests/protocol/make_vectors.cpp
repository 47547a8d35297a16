// Writes protocol/vectors/*.bin and *.json: each record type, a shm header and
// the datagrams (dgram_vectors.cpp). Values are set member by member here; the
// JSON is read back through the field tables, so a layout change shows up as a
// diff against the committed vectors.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "dgram_vectors.h"
#include "fovea_protocol.h"
#include "fovea_seat.h"
#include "sample_records.h"
#include "vector_json.h"
#include "vector_writer.h"

using namespace fovea::vectors;
using nlohmann::ordered_json;

namespace {

template <typename T>
void record(const VectorWriter& w, const std::string& name, const std::string& what, const T& rec) {
    ordered_json j;
    j["layout"] = "record";
    j["record_type"] = rec.h.type;
    j["size"] = sizeof rec;
    j["fields"] = fields_json(reinterpret_cast<const uint8_t*>(&rec), fields_of(rec.h.type));
    w.write(name, what, bytes(rec), j);
}

void write_vectors(const VectorWriter& w) {
    record(w, "gaze_sample", "raw binocular gaze: left eye valid with every field, right eye in a blink", gaze(FOVEA_REC_GAZE));
    record(w, "gaze_filtered", "filtered gaze: same shape as raw", gaze(FOVEA_REC_GAZE_FILTERED));

    fovea_gaze3d g3{};
    g3.h = hdr(FOVEA_REC_GAZE_3D, sizeof g3, 9);
    g3.h.flags = FOVEA_G3D_VALID | FOVEA_G3D_WORLD;
    const float o[2][3] = {{-0.0315f, 0, 0}, {0.0315f, 0, 0}};
    const float d[2][3] = {{0.0625f, 0, -1}, {-0.0625f, 0, -1}};
    std::memcpy(g3.origin, o, sizeof o);
    std::memcpy(g3.dir, d, sizeof d);
    g3.point[0] = 0; g3.point[1] = 0; g3.point[2] = -0.5f;
    g3.point_world[0] = 1; g3.point_world[1] = 1.5f; g3.point_world[2] = -0.75f;
    g3.miss_m = 0.001953125f;
    g3.depth_m = 0.5f;
    g3.vergence_deg = 7.25f;
    g3.quality = 0.875f;
    g3.method = FOVEA_VERGENCE_RAY_MIDPOINT;
    g3.source_seq = 41;
    record(w, "gaze3d", "3D gaze from the ray-midpoint method, with the world point", g3);

    record(w, "head_pose", "head pose, position and orientation valid, no device time", pose(5, 0.125f));

    fovea_head_pose world = pose(6, 0.375f); // head.world: a head pose in the room, the seat composed in
    world.h.type = FOVEA_REC_HEAD_WORLD;
    world.h.flags |= FOVEA_POSE_SEAT;
    world.sensor = 1;
    record(w, "head_world", "world head pose (head.world): the seat's attitude composed in", world);

    fovea_event ev{};
    ev.h = hdr(FOVEA_REC_EVENT, sizeof ev, 11);
    ev.event_type = FOVEA_EVENT_SACCADE;
    ev.phase = FOVEA_PHASE_OFFSET;
    ev.eye = 2;
    ev.onset_ns = 1000000000;
    ev.offset_ns = 1042000000;
    ev.amplitude_deg = 9.5f;
    ev.peak_velocity_dps = 412.0f;
    ev.duration_ms = 42.0f;
    ev.centroid_x_norm = 0.5f;
    ev.centroid_y_norm = 0.375f;
    ev.centroid_x_px = 960;
    ev.centroid_y_px = 405;
    record(w, "event", "saccade offset event with every field final", ev);

    fovea_metrics m{};
    m.h = hdr(FOVEA_REC_METRICS, sizeof m, 3);
    m.window_ns = 5000000000;
    m.concentration = 0.625f;
    m.fixation_rate_hz = 3.25f;
    m.fixation_mean_ms = 280;
    m.saccade_amplitude_deg = 4.5f;
    m.dwell_ms = 1250;
    m.coefficient_k = -0.25f;
    m.ipa_hz = NAN;
    m.lhipa = NAN;
    m.pupil_mm = 3.75f;
    m.valid = FOVEA_MET_CONCENTRATION | FOVEA_MET_FIXATION_RATE | FOVEA_MET_FIXATION_MEAN |
              FOVEA_MET_SACCADE_AMPLITUDE | FOVEA_MET_DWELL | FOVEA_MET_COEFFICIENT_K | FOVEA_MET_PUPIL;
    record(w, "metrics", "metrics over a 5 s window; IPA and LHIPA not yet available", m);

    fovea_device_status st{};
    st.h = hdr(FOVEA_REC_DEVICE_STATUS, sizeof st, 1);
    st.h.t_device_ns = FOVEA_TIME_NONE;
    st.state = FOVEA_DEV_LOST;
    st.capabilities = FOVEA_CAP_GAZE | FOVEA_CAP_BINOCULAR | FOVEA_CAP_PUPIL;
    st.nominal_rate_hz = 240;
    st.measured_rate_hz = 0;
    st.lag_ns = 4000000;
    st.error_code = 5;
    std::snprintf(st.name, sizeof st.name, "iscan0");
    std::snprintf(st.message, sizeof st.message, "no data for 1000 ms");
    record(w, "device_status", "device status: a lost ISCAN with an error code", st);

    fovea_gaze_prediction gp{};
    gp.h = hdr(FOVEA_REC_GAZE_PREDICTION, sizeof gp, 1);
    gp.t0_ns = 123456789000;
    gp.saccade_onset_ns = 123446789000;
    gp.landing_ns = 123486789000;
    gp.x_px = 812.5f;
    gp.y_px = 400.25f;
    gp.vx_px_s = 9000;
    gp.vy_px_s = -1500;
    gp.onset_x_px = 700;
    gp.onset_y_px = 420;
    gp.landing_x_px = 1100;
    gp.landing_y_px = 350.5f;
    gp.deg_per_px = 0.0234375f;
    gp.confidence = 0.5f;
    gp.error0_deg = 1.25f;
    gp.error_rate_deg_s = 0;
    gp.max_horizon_ms = 100;
    gp.phase = FOVEA_PRED_SACCADE;
    gp.eye = 2;
    gp.valid = FOVEA_PRED_VALID | FOVEA_PRED_LANDING;
    gp.screen_w_px = 1920;
    gp.screen_h_px = 1080;
    gp.profile_exp = 1;
    gp.source_seq = 4711;
    record(w, "gaze_prediction", "gaze prediction mid-saccade: landing point and time set", gp);

    fovea_seat_state seat{};
    seat.h = hdr(FOVEA_REC_SEAT_STATE, sizeof seat, 2);
    seat.flags = FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED | FOVEA_SEAT_CONTROLLED | FOVEA_SEAT_MOVING | FOVEA_SEAT_LIMIT;
    seat.fault_code = 0;
    seat.command_seq = 42;
    seat.pitch_deg = 12.5f;
    seat.roll_deg = -3.25f;
    seat.pitch_rate_dps = 20;
    seat.roll_rate_dps = -1.5f;
    seat.cmd_pitch_deg = 12.75f;
    seat.cmd_roll_deg = -3.5f;
    seat.cmd_pitch_rate_dps = 20.5f;
    seat.cmd_roll_rate_dps = -2;
    record(w, "seat_state", "seat state: moving under control, the envelope clamped the target", seat);

    // Shared-memory header with two streams (the rest of the table zeroed).
    fovea_shm_header sh{};
    sh.magic = FOVEA_SHM_MAGIC;
    sh.version = FOVEA_PROTOCOL_VERSION;
    sh.header_size = sizeof sh;
    sh.segment_size = 1728 + 8192 * 192 + 256 * 192;
    sh.generation = 0x0123456789abcdefull;
    sh.start_ns = 1000;
    sh.heartbeat_ns = 2000;
    sh.realtime_offset_ns = 1765756800000000000;
    sh.state = FOVEA_SHM_STATE_RUNNING;
    sh.stream_count = 2;
    sh.notify_any = 77;
    sh.daemon_pid = 4242;
    fovea_stream_desc& s0 = sh.streams[0];
    s0.stream_id = FOVEA_STREAM_GAZE;
    s0.record_type = FOVEA_REC_GAZE;
    s0.record_size = sizeof(fovea_gaze_sample);
    s0.slot_size = 192;
    s0.slot_count = 8192;
    s0.flags = FOVEA_STREAM_ACTIVE;
    s0.ring_offset = 1728;
    s0.write_seq = 12345;
    s0.notify = 12345;
    std::snprintf(s0.name, sizeof s0.name, "gaze");
    fovea_stream_desc& s1 = sh.streams[1];
    s1.stream_id = FOVEA_STREAM_GAZE_FILTERED; // descriptor i describes stream i
    s1.record_type = FOVEA_REC_GAZE_FILTERED;
    s1.record_size = sizeof(fovea_gaze_sample);
    s1.slot_size = 192;
    s1.slot_count = 256;
    s1.flags = FOVEA_STREAM_ACTIVE;
    s1.ring_offset = 1728 + 8192 * 192;
    s1.write_seq = 2;
    s1.notify = 2;
    s1.demand = 1;
    std::snprintf(s1.name, sizeof s1.name, "gaze.filtered");
    {
        ordered_json j;
        j["layout"] = "shm_header";
        j["size"] = sizeof sh;
        j["fields"] = fields_json(reinterpret_cast<const uint8_t*>(&sh), shm_header_fields(2));
        w.write("shm_header", "segment header with two streams in use (16 descriptors, rest zero)", bytes(sh), j);
    }

    write_datagram_vectors(w);
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: fovea-make-vectors DIR\n");
        return 2;
    }
    try {
        write_vectors(VectorWriter(argv[1]));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-make-vectors: %s\n", e.what());
        return 1;
    }
    return 0;
}


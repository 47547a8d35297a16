// Field tables of every protocol struct (name, offset, kind), built with
// offsetof from the header itself: the vector generator writes JSON through
// them and the vector tests read binary through them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fovea_protocol.h"
#include "fovea_seat.h"

namespace fovea::vectors {

enum class Kind { U8, U16, U32, U64, I64, F32, Chars };

struct Field {
    std::string name;
    size_t offset;
    Kind kind;
    size_t len = 0;   // Chars only
    int since = 0;    // protocol minor that added the field (1.0 wrote zero there)
};

inline void add_header(std::vector<Field>& f, size_t base) {
    f.push_back({"h.type", base + offsetof(fovea_record_header, type), Kind::U16});
    f.push_back({"h.size", base + offsetof(fovea_record_header, size), Kind::U16});
    f.push_back({"h.device_id", base + offsetof(fovea_record_header, device_id), Kind::U16});
    f.push_back({"h.flags", base + offsetof(fovea_record_header, flags), Kind::U16});
    f.push_back({"h.seq", base + offsetof(fovea_record_header, seq), Kind::U64});
    f.push_back({"h.t_host_ns", base + offsetof(fovea_record_header, t_host_ns), Kind::I64});
    f.push_back({"h.t_device_ns", base + offsetof(fovea_record_header, t_device_ns), Kind::I64});
}

inline void add_f32s(std::vector<Field>& f, const std::string& name, size_t off, int n) {
    for (int i = 0; i < n; ++i)
        f.push_back({n == 1 ? name : name + "[" + std::to_string(i) + "]", off + size_t(i) * 4, Kind::F32});
}

#define FOVEA_F(S, m, k) f.push_back({#m, offsetof(S, m), Kind::k})

inline std::vector<Field> fields_of(uint32_t type) {
    std::vector<Field> f;
    add_header(f, 0);
    switch (type) {
    case FOVEA_REC_GAZE:
    case FOVEA_REC_GAZE_FILTERED:
        for (int e = 0; e < 2; ++e) {
            std::string p = "eye[" + std::to_string(e) + "].";
            size_t o = offsetof(fovea_gaze_sample, eye) + size_t(e) * sizeof(fovea_eye);
            add_f32s(f, p + "x_norm", o + offsetof(fovea_eye, x_norm), 1);
            add_f32s(f, p + "y_norm", o + offsetof(fovea_eye, y_norm), 1);
            add_f32s(f, p + "x_px", o + offsetof(fovea_eye, x_px), 1);
            add_f32s(f, p + "y_px", o + offsetof(fovea_eye, y_px), 1);
            add_f32s(f, p + "pupil_mm", o + offsetof(fovea_eye, pupil_mm), 1);
            add_f32s(f, p + "pos_mm", o + offsetof(fovea_eye, pos_mm), 3);
            add_f32s(f, p + "distance_mm", o + offsetof(fovea_eye, distance_mm), 1);
            add_f32s(f, p + "raw", o + offsetof(fovea_eye, raw), 2);
            f.push_back({p + "valid", o + offsetof(fovea_eye, valid), Kind::U32});
        }
        FOVEA_F(fovea_gaze_sample, source_seq, U64);
        break;
    case FOVEA_REC_GAZE_3D:
        add_f32s(f, "origin", offsetof(fovea_gaze3d, origin), 6);
        add_f32s(f, "dir", offsetof(fovea_gaze3d, dir), 6);
        add_f32s(f, "point", offsetof(fovea_gaze3d, point), 3);
        add_f32s(f, "point_world", offsetof(fovea_gaze3d, point_world), 3);
        FOVEA_F(fovea_gaze3d, miss_m, F32);
        FOVEA_F(fovea_gaze3d, depth_m, F32);
        FOVEA_F(fovea_gaze3d, vergence_deg, F32);
        FOVEA_F(fovea_gaze3d, quality, F32);
        FOVEA_F(fovea_gaze3d, method, U32);
        FOVEA_F(fovea_gaze3d, source_seq, U64);
        break;
    case FOVEA_REC_HEAD_POSE:
    case FOVEA_REC_HEAD_WORLD:
        add_f32s(f, "position_m", offsetof(fovea_head_pose, position_m), 3);
        add_f32s(f, "orientation", offsetof(fovea_head_pose, orientation), 4);
        FOVEA_F(fovea_head_pose, sensor, U32);
        break;
    case FOVEA_REC_EVENT:
        FOVEA_F(fovea_event, event_type, U16);
        FOVEA_F(fovea_event, phase, U16);
        FOVEA_F(fovea_event, eye, U32);
        FOVEA_F(fovea_event, onset_ns, I64);
        FOVEA_F(fovea_event, offset_ns, I64);
        FOVEA_F(fovea_event, amplitude_deg, F32);
        FOVEA_F(fovea_event, peak_velocity_dps, F32);
        FOVEA_F(fovea_event, duration_ms, F32);
        FOVEA_F(fovea_event, centroid_x_norm, F32);
        FOVEA_F(fovea_event, centroid_y_norm, F32);
        FOVEA_F(fovea_event, centroid_x_px, F32);
        FOVEA_F(fovea_event, centroid_y_px, F32);
        break;
    case FOVEA_REC_METRICS:
        FOVEA_F(fovea_metrics, window_ns, I64);
        FOVEA_F(fovea_metrics, concentration, F32);
        FOVEA_F(fovea_metrics, fixation_rate_hz, F32);
        FOVEA_F(fovea_metrics, fixation_mean_ms, F32);
        FOVEA_F(fovea_metrics, saccade_amplitude_deg, F32);
        FOVEA_F(fovea_metrics, dwell_ms, F32);
        FOVEA_F(fovea_metrics, coefficient_k, F32);
        FOVEA_F(fovea_metrics, ipa_hz, F32);
        FOVEA_F(fovea_metrics, lhipa, F32);
        FOVEA_F(fovea_metrics, pupil_mm, F32);
        FOVEA_F(fovea_metrics, valid, U32);
        break;
    case FOVEA_REC_DEVICE_STATUS:
        FOVEA_F(fovea_device_status, state, U32);
        FOVEA_F(fovea_device_status, capabilities, U32);
        FOVEA_F(fovea_device_status, nominal_rate_hz, F32);
        FOVEA_F(fovea_device_status, measured_rate_hz, F32);
        FOVEA_F(fovea_device_status, lag_ns, I64);
        FOVEA_F(fovea_device_status, error_code, U32);
        f.push_back({"name", offsetof(fovea_device_status, name), Kind::Chars, 32});
        f.push_back({"message", offsetof(fovea_device_status, message), Kind::Chars, 56});
        break;
    case FOVEA_REC_SEAT_STATE:
        FOVEA_F(fovea_seat_state, flags, U32);
        FOVEA_F(fovea_seat_state, fault_code, U32);
        FOVEA_F(fovea_seat_state, command_seq, U64);
        FOVEA_F(fovea_seat_state, pitch_deg, F32);
        FOVEA_F(fovea_seat_state, roll_deg, F32);
        FOVEA_F(fovea_seat_state, pitch_rate_dps, F32);
        FOVEA_F(fovea_seat_state, roll_rate_dps, F32);
        FOVEA_F(fovea_seat_state, cmd_pitch_deg, F32);
        FOVEA_F(fovea_seat_state, cmd_roll_deg, F32);
        FOVEA_F(fovea_seat_state, cmd_pitch_rate_dps, F32);
        FOVEA_F(fovea_seat_state, cmd_roll_rate_dps, F32);
        break;
    case FOVEA_REC_GAZE_PREDICTION:
        FOVEA_F(fovea_gaze_prediction, t0_ns, I64);
        FOVEA_F(fovea_gaze_prediction, saccade_onset_ns, I64);
        FOVEA_F(fovea_gaze_prediction, landing_ns, I64);
        { // 13 consecutive floats from x_px to max_horizon_ms
            size_t o = offsetof(fovea_gaze_prediction, x_px);
            for (const char* m : {"x_px", "y_px", "vx_px_s", "vy_px_s", "onset_x_px", "onset_y_px", "landing_x_px",
                                  "landing_y_px", "deg_per_px", "confidence", "error0_deg", "error_rate_deg_s",
                                  "max_horizon_ms"}) {
                f.push_back({m, o, Kind::F32});
                o += 4;
            }
        }
        FOVEA_F(fovea_gaze_prediction, phase, U8);
        FOVEA_F(fovea_gaze_prediction, eye, U8);
        FOVEA_F(fovea_gaze_prediction, valid, U16);
        FOVEA_F(fovea_gaze_prediction, screen_w_px, F32);
        FOVEA_F(fovea_gaze_prediction, screen_h_px, F32);
        FOVEA_F(fovea_gaze_prediction, profile_exp, F32);
        FOVEA_F(fovea_gaze_prediction, source_seq, U64);
        break;
    default: break;
    }
    return f;
}

inline std::vector<Field> dgram_header_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_dgram_header, magic, U32);
    FOVEA_F(fovea_dgram_header, version, U8);
    f.push_back({"minor", offsetof(fovea_dgram_header, minor), Kind::U8, 0, 1});
    FOVEA_F(fovea_dgram_header, kind, U8);
    f.push_back({"header_words", offsetof(fovea_dgram_header, header_words), Kind::U8, 0, 1});
    FOVEA_F(fovea_dgram_header, stream_id, U32);
    FOVEA_F(fovea_dgram_header, record_size, U16);
    FOVEA_F(fovea_dgram_header, count, U16);
    FOVEA_F(fovea_dgram_header, generation, U64);
    FOVEA_F(fovea_dgram_header, dgram_seq, U64);
    FOVEA_F(fovea_dgram_header, first_seq, U64);
    return f;
}

inline std::vector<Field> subscribe_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_subscribe_body, stream_mask, U32);
    FOVEA_F(fovea_subscribe_body, max_rate_hz, U32);
    FOVEA_F(fovea_subscribe_body, batch, U32);
    FOVEA_F(fovea_subscribe_body, lease_ms, U32);
    FOVEA_F(fovea_subscribe_body, client_nonce, U64);
    return f;
}

inline std::vector<Field> dgram_ext_fields() {
    std::vector<Field> f;
    f.push_back({"record_type", offsetof(fovea_dgram_ext, record_type), Kind::U32, 0, 1});
    return f;
}

inline std::vector<Field> ack_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_ack_body, client_nonce, U64);
    FOVEA_F(fovea_ack_body, lease_ms, U32);
    FOVEA_F(fovea_ack_body, status, U32);
    return f;
}

// The bodies of 1.1's datagram kinds (reserved words left out: they are zero).
inline std::vector<Field> challenge_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_challenge_body, client_nonce, U64);
    FOVEA_F(fovea_challenge_body, cookie, U64);
    FOVEA_F(fovea_challenge_body, valid_ms, U32);
    return f;
}

inline std::vector<Field> cookie_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_cookie_body, cookie, U64);
    return f;
}

inline std::vector<Field> time_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_time_body, client_nonce, U64);
    FOVEA_F(fovea_time_body, t0_client_ns, I64);
    FOVEA_F(fovea_time_body, t1_daemon_ns, I64);
    FOVEA_F(fovea_time_body, t2_daemon_ns, I64);
    return f;
}

inline std::vector<Field> streams_fields() {
    std::vector<Field> f;
    FOVEA_F(fovea_streams_body, client_nonce, U64);
    FOVEA_F(fovea_streams_body, first, U32);
    FOVEA_F(fovea_streams_body, total, U16);
    FOVEA_F(fovea_streams_body, count, U16);
    FOVEA_F(fovea_streams_body, entry_size, U16);
    return f;
}

inline std::vector<Field> stream_entry_fields() {
    std::vector<Field> f;
    f.push_back({"name", offsetof(fovea_stream_entry, name), Kind::Chars, sizeof(fovea_stream_entry::name)});
    FOVEA_F(fovea_stream_entry, stream_id, U32);
    FOVEA_F(fovea_stream_entry, record_type, U32);
    FOVEA_F(fovea_stream_entry, record_size, U32);
    FOVEA_F(fovea_stream_entry, flags, U32);
    return f;
}

inline std::vector<Field> shm_header_fields(uint32_t streams) {
    std::vector<Field> f;
    FOVEA_F(fovea_shm_header, magic, U64);
    FOVEA_F(fovea_shm_header, version, U32);
    FOVEA_F(fovea_shm_header, header_size, U32);
    FOVEA_F(fovea_shm_header, segment_size, U64);
    FOVEA_F(fovea_shm_header, generation, U64);
    FOVEA_F(fovea_shm_header, start_ns, I64);
    FOVEA_F(fovea_shm_header, heartbeat_ns, I64);
    FOVEA_F(fovea_shm_header, realtime_offset_ns, I64);
    FOVEA_F(fovea_shm_header, state, U32);
    FOVEA_F(fovea_shm_header, stream_count, U32);
    FOVEA_F(fovea_shm_header, notify_any, U32);
    FOVEA_F(fovea_shm_header, daemon_pid, U32);
    f.push_back({"minor_version", offsetof(fovea_shm_header, minor_version), Kind::U32, 0, 1});
    f.push_back({"stream_total", offsetof(fovea_shm_header, stream_total), Kind::U32, 0, 1});
    f.push_back({"stream_table_offset", offsetof(fovea_shm_header, stream_table_offset), Kind::U64, 0, 1});
    f.push_back({"stream_desc_size", offsetof(fovea_shm_header, stream_desc_size), Kind::U32, 0, 1});
    for (uint32_t i = 0; i < streams; ++i) {
        std::string p = "streams[" + std::to_string(i) + "].";
        size_t o = offsetof(fovea_shm_header, streams) + i * sizeof(fovea_stream_desc);
        f.push_back({p + "stream_id", o + offsetof(fovea_stream_desc, stream_id), Kind::U32});
        f.push_back({p + "record_type", o + offsetof(fovea_stream_desc, record_type), Kind::U32});
        f.push_back({p + "record_size", o + offsetof(fovea_stream_desc, record_size), Kind::U32});
        f.push_back({p + "slot_size", o + offsetof(fovea_stream_desc, slot_size), Kind::U32});
        f.push_back({p + "slot_count", o + offsetof(fovea_stream_desc, slot_count), Kind::U32});
        f.push_back({p + "flags", o + offsetof(fovea_stream_desc, flags), Kind::U32});
        f.push_back({p + "ring_offset", o + offsetof(fovea_stream_desc, ring_offset), Kind::U64});
        f.push_back({p + "write_seq", o + offsetof(fovea_stream_desc, write_seq), Kind::U64});
        f.push_back({p + "notify", o + offsetof(fovea_stream_desc, notify), Kind::U32});
        f.push_back({p + "demand", o + offsetof(fovea_stream_desc, demand), Kind::U32});
        f.push_back({p + "name", o + offsetof(fovea_stream_desc, name), Kind::Chars, 32});
    }
    return f;
}

#undef FOVEA_F

} // namespace fovea::vectors

#include "sessions/channels/record_channels.h"

#include "fovea_protocol.h"
#include "fovea_seat.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace fovea::sessions {

namespace {

#define HDR(T)                                                                                                        \
    {"seq", "count", "Sequence", offsetof(T, h.seq), Field::u64, 0},                                                  \
        {"t_host_ns", "ns", "TimeHost", offsetof(T, h.t_host_ns), Field::i64, 0},                                     \
        {"t_device_ns", "ns", "TimeDevice", offsetof(T, h.t_device_ns), Field::i64, 0},                               \
        {"device_id", "id", "Device", offsetof(T, h.device_id), Field::u16, 0},                                       \
        {"flags", "bitmask", "Flags", offsetof(T, h.flags), Field::u16, 0}

#define EYE(E, N)                                                                                                     \
    {N "_x_norm", "normalized", "ScreenX", offsetof(fovea_gaze_sample, eye[E].x_norm), Field::f32, 0},                 \
        {N "_y_norm", "normalized", "ScreenY", offsetof(fovea_gaze_sample, eye[E].y_norm), Field::f32, 0},             \
        {N "_x_px", "pixels", "ScreenX", offsetof(fovea_gaze_sample, eye[E].x_px), Field::f32, 0},                     \
        {N "_y_px", "pixels", "ScreenY", offsetof(fovea_gaze_sample, eye[E].y_px), Field::f32, 0},                     \
        {N "_pupil_mm", "mm", "PupilDiameter", offsetof(fovea_gaze_sample, eye[E].pupil_mm), Field::f32, 0},           \
        {N "_pos_x_mm", "mm", "EyePositionX", offsetof(fovea_gaze_sample, eye[E].pos_mm[0]), Field::f32, 0},           \
        {N "_pos_y_mm", "mm", "EyePositionY", offsetof(fovea_gaze_sample, eye[E].pos_mm[1]), Field::f32, 0},           \
        {N "_pos_z_mm", "mm", "EyePositionZ", offsetof(fovea_gaze_sample, eye[E].pos_mm[2]), Field::f32, 0},           \
        {N "_distance_mm", "mm", "EyeDistance", offsetof(fovea_gaze_sample, eye[E].distance_mm), Field::f32, 0},       \
        {N "_raw_0", "device", "RawMeasure", offsetof(fovea_gaze_sample, eye[E].raw[0]), Field::f32, 0},               \
        {N "_raw_1", "device", "RawMeasure", offsetof(fovea_gaze_sample, eye[E].raw[1]), Field::f32, 0},               \
        {N "_valid", "bitmask", "Flags", offsetof(fovea_gaze_sample, eye[E].valid), Field::u32, 0}

#define F32(T, f, label, unit, type) {label, unit, type, offsetof(T, f), Field::f32, 0}

constexpr ChannelDef kGaze[] = {
    HDR(fovea_gaze_sample), EYE(0, "left"), EYE(1, "right"),
    {"source_seq", "count", "Sequence", offsetof(fovea_gaze_sample, source_seq), Field::u64, 0},
};

constexpr ChannelDef kGaze3d[] = {
    HDR(fovea_gaze3d),
    F32(fovea_gaze3d, origin[0][0], "left_origin_x", "m", "PositionX"),
    F32(fovea_gaze3d, origin[0][1], "left_origin_y", "m", "PositionY"),
    F32(fovea_gaze3d, origin[0][2], "left_origin_z", "m", "PositionZ"),
    F32(fovea_gaze3d, origin[1][0], "right_origin_x", "m", "PositionX"),
    F32(fovea_gaze3d, origin[1][1], "right_origin_y", "m", "PositionY"),
    F32(fovea_gaze3d, origin[1][2], "right_origin_z", "m", "PositionZ"),
    F32(fovea_gaze3d, dir[0][0], "left_dir_x", "unit", "DirectionX"),
    F32(fovea_gaze3d, dir[0][1], "left_dir_y", "unit", "DirectionY"),
    F32(fovea_gaze3d, dir[0][2], "left_dir_z", "unit", "DirectionZ"),
    F32(fovea_gaze3d, dir[1][0], "right_dir_x", "unit", "DirectionX"),
    F32(fovea_gaze3d, dir[1][1], "right_dir_y", "unit", "DirectionY"),
    F32(fovea_gaze3d, dir[1][2], "right_dir_z", "unit", "DirectionZ"),
    F32(fovea_gaze3d, point[0], "point_x", "m", "PositionX"),
    F32(fovea_gaze3d, point[1], "point_y", "m", "PositionY"),
    F32(fovea_gaze3d, point[2], "point_z", "m", "PositionZ"),
    F32(fovea_gaze3d, point_world[0], "world_x", "m", "PositionX"),
    F32(fovea_gaze3d, point_world[1], "world_y", "m", "PositionY"),
    F32(fovea_gaze3d, point_world[2], "world_z", "m", "PositionZ"),
    F32(fovea_gaze3d, miss_m, "miss_m", "m", "Distance"),
    F32(fovea_gaze3d, depth_m, "depth_m", "m", "Distance"),
    F32(fovea_gaze3d, vergence_deg, "vergence_deg", "degrees", "Angle"),
    F32(fovea_gaze3d, quality, "quality", "ratio", "Quality"),
    {"method", "enum", "Method", offsetof(fovea_gaze3d, method), Field::u32, 0},
    {"source_seq", "count", "Sequence", offsetof(fovea_gaze3d, source_seq), Field::u64, 0},
};

constexpr ChannelDef kHead[] = {
    HDR(fovea_head_pose),
    F32(fovea_head_pose, position_m[0], "position_x", "m", "PositionX"),
    F32(fovea_head_pose, position_m[1], "position_y", "m", "PositionY"),
    F32(fovea_head_pose, position_m[2], "position_z", "m", "PositionZ"),
    F32(fovea_head_pose, orientation[0], "orientation_w", "quaternion", "OrientationW"),
    F32(fovea_head_pose, orientation[1], "orientation_x", "quaternion", "OrientationX"),
    F32(fovea_head_pose, orientation[2], "orientation_y", "quaternion", "OrientationY"),
    F32(fovea_head_pose, orientation[3], "orientation_z", "quaternion", "OrientationZ"),
    {"sensor", "id", "Sensor", offsetof(fovea_head_pose, sensor), Field::u32, 0},
};

constexpr ChannelDef kEvent[] = {
    HDR(fovea_event),
    {"event_type", "enum", "EventType", offsetof(fovea_event, event_type), Field::u16, 0},
    {"phase", "enum", "EventPhase", offsetof(fovea_event, phase), Field::u16, 0},
    {"eye", "enum", "Eye", offsetof(fovea_event, eye), Field::u32, 0},
    {"onset_ns", "ns", "TimeHost", offsetof(fovea_event, onset_ns), Field::i64, 0},
    {"offset_ns", "ns", "TimeHost", offsetof(fovea_event, offset_ns), Field::i64, 0},
    F32(fovea_event, amplitude_deg, "amplitude_deg", "degrees", "Angle"),
    F32(fovea_event, peak_velocity_dps, "peak_velocity_dps", "degrees/s", "Velocity"),
    F32(fovea_event, duration_ms, "duration_ms", "ms", "Duration"),
    F32(fovea_event, centroid_x_norm, "centroid_x_norm", "normalized", "ScreenX"),
    F32(fovea_event, centroid_y_norm, "centroid_y_norm", "normalized", "ScreenY"),
    F32(fovea_event, centroid_x_px, "centroid_x_px", "pixels", "ScreenX"),
    F32(fovea_event, centroid_y_px, "centroid_y_px", "pixels", "ScreenY"),
};

constexpr ChannelDef kMetrics[] = {
    HDR(fovea_metrics),
    {"window_ns", "ns", "Duration", offsetof(fovea_metrics, window_ns), Field::i64, 0},
    F32(fovea_metrics, concentration, "concentration", "ratio", "Concentration"),
    F32(fovea_metrics, fixation_rate_hz, "fixation_rate_hz", "Hz", "Rate"),
    F32(fovea_metrics, fixation_mean_ms, "fixation_mean_ms", "ms", "Duration"),
    F32(fovea_metrics, saccade_amplitude_deg, "saccade_amplitude_deg", "degrees", "Angle"),
    F32(fovea_metrics, dwell_ms, "dwell_ms", "ms", "Duration"),
    F32(fovea_metrics, coefficient_k, "coefficient_k", "z", "CoefficientK"),
    F32(fovea_metrics, ipa_hz, "ipa_hz", "Hz", "IPA"),
    F32(fovea_metrics, lhipa, "lhipa", "Hz", "LHIPA"),
    F32(fovea_metrics, pupil_mm, "pupil_mm", "mm", "PupilDiameter"),
    {"valid", "bitmask", "Flags", offsetof(fovea_metrics, valid), Field::u32, 0},
};

constexpr ChannelDef kStatus[] = {
    HDR(fovea_device_status),
    {"state", "enum", "DeviceState", offsetof(fovea_device_status, state), Field::u32, 0},
    {"capabilities", "bitmask", "Flags", offsetof(fovea_device_status, capabilities), Field::u32, 0},
    F32(fovea_device_status, nominal_rate_hz, "nominal_rate_hz", "Hz", "Rate"),
    F32(fovea_device_status, measured_rate_hz, "measured_rate_hz", "Hz", "Rate"),
    {"lag_ns", "ns", "Duration", offsetof(fovea_device_status, lag_ns), Field::i64, 0},
    {"error_code", "code", "Error", offsetof(fovea_device_status, error_code), Field::u32, 0},
    {"name", "text", "DeviceName", offsetof(fovea_device_status, name), Field::text, 32},
    {"message", "text", "Message", offsetof(fovea_device_status, message), Field::text, 56},
};

constexpr ChannelDef kPrediction[] = {
    HDR(fovea_gaze_prediction),
    {"t0_ns", "ns", "TimeHost", offsetof(fovea_gaze_prediction, t0_ns), Field::i64, 0},
    {"saccade_onset_ns", "ns", "TimeHost", offsetof(fovea_gaze_prediction, saccade_onset_ns), Field::i64, 0},
    {"landing_ns", "ns", "TimeHost", offsetof(fovea_gaze_prediction, landing_ns), Field::i64, 0},
    F32(fovea_gaze_prediction, x_px, "x_px", "pixels", "ScreenX"),
    F32(fovea_gaze_prediction, y_px, "y_px", "pixels", "ScreenY"),
    F32(fovea_gaze_prediction, vx_px_s, "vx_px_s", "pixels/s", "VelocityX"),
    F32(fovea_gaze_prediction, vy_px_s, "vy_px_s", "pixels/s", "VelocityY"),
    F32(fovea_gaze_prediction, onset_x_px, "onset_x_px", "pixels", "ScreenX"),
    F32(fovea_gaze_prediction, onset_y_px, "onset_y_px", "pixels", "ScreenY"),
    F32(fovea_gaze_prediction, landing_x_px, "landing_x_px", "pixels", "ScreenX"),
    F32(fovea_gaze_prediction, landing_y_px, "landing_y_px", "pixels", "ScreenY"),
    F32(fovea_gaze_prediction, deg_per_px, "deg_per_px", "degrees/pixel", "Scale"),
    F32(fovea_gaze_prediction, confidence, "confidence", "ratio", "Confidence"),
    F32(fovea_gaze_prediction, error0_deg, "error0_deg", "degrees", "Angle"),
    F32(fovea_gaze_prediction, error_rate_deg_s, "error_rate_deg_s", "degrees/s", "Velocity"),
    F32(fovea_gaze_prediction, max_horizon_ms, "max_horizon_ms", "ms", "Duration"),
    {"phase", "enum", "EventType", offsetof(fovea_gaze_prediction, phase), Field::u8, 0},
    {"eye", "enum", "Eye", offsetof(fovea_gaze_prediction, eye), Field::u8, 0},
    {"valid", "bitmask", "Flags", offsetof(fovea_gaze_prediction, valid), Field::u16, 0},
    F32(fovea_gaze_prediction, screen_w_px, "screen_w_px", "pixels", "ScreenWidth"),
    F32(fovea_gaze_prediction, screen_h_px, "screen_h_px", "pixels", "ScreenHeight"),
    F32(fovea_gaze_prediction, profile_exp, "profile_exp", "exponent", "Profile"),
    {"source_seq", "count", "Sequence", offsetof(fovea_gaze_prediction, source_seq), Field::u64, 0},
};

constexpr ChannelDef kSeat[] = {
    HDR(fovea_seat_state),
    {"flags_seat", "bitmask", "Flags", offsetof(fovea_seat_state, flags), Field::u32, 0},
    {"fault_code", "code", "Error", offsetof(fovea_seat_state, fault_code), Field::u32, 0},
    {"command_seq", "count", "Sequence", offsetof(fovea_seat_state, command_seq), Field::u64, 0},
    F32(fovea_seat_state, pitch_deg, "pitch_deg", "degrees", "Pitch"),
    F32(fovea_seat_state, roll_deg, "roll_deg", "degrees", "Roll"),
    F32(fovea_seat_state, pitch_rate_dps, "pitch_rate_dps", "degrees/s", "PitchRate"),
    F32(fovea_seat_state, roll_rate_dps, "roll_rate_dps", "degrees/s", "RollRate"),
    F32(fovea_seat_state, cmd_pitch_deg, "cmd_pitch_deg", "degrees", "Pitch"),
    F32(fovea_seat_state, cmd_roll_deg, "cmd_roll_deg", "degrees", "Roll"),
    F32(fovea_seat_state, cmd_pitch_rate_dps, "cmd_pitch_rate_dps", "degrees/s", "PitchRate"),
    F32(fovea_seat_state, cmd_roll_rate_dps, "cmd_roll_rate_dps", "degrees/s", "RollRate"),
};

const RecordLayout kLayouts[] = {
    {FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), "Gaze", kGaze, false},
    {FOVEA_REC_GAZE_FILTERED, sizeof(fovea_gaze_sample), "Gaze", kGaze, false},
    {FOVEA_REC_GAZE_3D, sizeof(fovea_gaze3d), "Gaze3D", kGaze3d, false},
    {FOVEA_REC_HEAD_POSE, sizeof(fovea_head_pose), "MoCap", kHead, false},
    {FOVEA_REC_HEAD_WORLD, sizeof(fovea_head_pose), "MoCap", kHead, false},
    {FOVEA_REC_EVENT, sizeof(fovea_event), "GazeEvents", kEvent, false},
    {FOVEA_REC_METRICS, sizeof(fovea_metrics), "GazeMetrics", kMetrics, false},
    {FOVEA_REC_DEVICE_STATUS, sizeof(fovea_device_status), "DeviceStatus", kStatus, true},
    {FOVEA_REC_GAZE_PREDICTION, sizeof(fovea_gaze_prediction), "GazePrediction", kPrediction, false},
    {FOVEA_REC_SEAT_STATE, sizeof(fovea_seat_state), "SeatState", kSeat, false},
};

template <class T> double load(const uint8_t *p)
{
    T v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
}

template <class T> void store(uint8_t *p, double d)
{
    // Out-of-range or NaN input (a damaged file) becomes 0, never UB.
    T v{};
    if constexpr (std::is_floating_point_v<T>)
        v = static_cast<T>(d);
    else if (std::isfinite(d) && d >= double(std::numeric_limits<T>::min()) &&
             d < std::ldexp(1.0, std::numeric_limits<T>::digits))
        v = static_cast<T>(d);
    std::memcpy(p, &v, sizeof v);
}

double get(const ChannelDef &c, const uint8_t *r)
{
    const uint8_t *p = r + c.offset;
    switch (c.field) {
    case Field::u8: return *p;
    case Field::u16: return load<uint16_t>(p);
    case Field::u32: return load<uint32_t>(p);
    case Field::u64: return load<uint64_t>(p);
    case Field::i64: return load<int64_t>(p);
    case Field::f32: return load<float>(p);
    case Field::text: return 0;
    }
    return 0;
}

void put(const ChannelDef &c, uint8_t *r, double d)
{
    uint8_t *p = r + c.offset;
    switch (c.field) {
    case Field::u8: store<uint8_t>(p, d); break;
    case Field::u16: store<uint16_t>(p, d); break;
    case Field::u32: store<uint32_t>(p, d); break;
    case Field::u64: store<uint64_t>(p, d); break;
    case Field::i64: store<int64_t>(p, d); break;
    case Field::f32: store<float>(p, d); break;
    case Field::text: break;
    }
}

void init_record(const RecordLayout &l, void *record)
{
    std::memset(record, 0, l.record_size);
    auto *h = static_cast<fovea_record_header *>(record);
    h->type = static_cast<uint16_t>(l.record_type);
    h->size = static_cast<uint16_t>(l.record_size);
}

} // namespace

const RecordLayout *layout_for(uint32_t record_type)
{
    for (const RecordLayout &l : kLayouts)
        if (l.record_type == record_type) return &l;
    return nullptr;
}

void to_values(const RecordLayout &l, const void *record, double *out)
{
    const auto *r = static_cast<const uint8_t *>(record);
    for (const ChannelDef &c : l.channels) *out++ = get(c, r);
}

void to_strings(const RecordLayout &l, const void *record, std::string *out)
{
    const auto *r = static_cast<const uint8_t *>(record);
    for (const ChannelDef &c : l.channels) {
        if (c.field == Field::text) {
            const char *s = reinterpret_cast<const char *>(r + c.offset);
            out->assign(s, strnlen(s, c.size));
        } else {
            char buf[32];
            const auto res = std::to_chars(buf, buf + sizeof buf, get(c, r));
            out->assign(buf, res.ptr);
        }
        ++out;
    }
}

void from_values(const RecordLayout &l, std::span<const double> values, void *record)
{
    init_record(l, record);
    auto *r = static_cast<uint8_t *>(record);
    for (size_t i = 0; i < l.channels.size() && i < values.size(); ++i) put(l.channels[i], r, values[i]);
}

void from_strings(const RecordLayout &l, std::span<const std::string> values, void *record)
{
    init_record(l, record);
    auto *r = static_cast<uint8_t *>(record);
    for (size_t i = 0; i < l.channels.size() && i < values.size(); ++i) {
        const ChannelDef &c = l.channels[i];
        const std::string &s = values[i];
        if (c.field == Field::text) {
            std::memcpy(r + c.offset, s.data(), std::min<size_t>(s.size(), c.size - 1u));
            continue;
        }
        double d = 0;
        std::from_chars(s.data(), s.data() + s.size(), d);
        put(c, r, d);
    }
}

} // namespace fovea::sessions

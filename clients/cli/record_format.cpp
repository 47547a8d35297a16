#include "record_format.h"

#include <cmath>

#include <fmt/format.h>

#include "fovea_seat.h"

namespace fovea::cli {

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json header(const fovea_record_header& h) {
    return {{"type", h.type}, {"seq", h.seq}, {"device_id", h.device_id}, {"flags", h.flags},
            {"t_host_ns", h.t_host_ns},
            {"t_device_ns", h.t_device_ns == FOVEA_TIME_NONE ? json(nullptr) : json(h.t_device_ns)}};
}

json eye(const fovea_eye& e) {
    return {{"valid", e.valid}, {"x_norm", num(e.x_norm)}, {"y_norm", num(e.y_norm)},
            {"x_px", num(e.x_px)}, {"y_px", num(e.y_px)}, {"pupil_mm", num(e.pupil_mm)},
            {"pos_mm", {num(e.pos_mm[0]), num(e.pos_mm[1]), num(e.pos_mm[2])}},
            {"distance_mm", num(e.distance_mm)}, {"raw", {num(e.raw[0]), num(e.raw[1])}}};
}

json vec3(const float* v) { return {num(v[0]), num(v[1]), num(v[2])}; }

std::string eye_text(const fovea_eye& e) {
    if (!(e.valid & FOVEA_EYE_GAZE)) return (e.valid & FOVEA_EYE_BLINK) ? "   (blink)         " : "   (no data)       ";
    return fmt::format("({:7.1f},{:7.1f})", e.x_px, e.y_px);
}

} // namespace

std::string seat_flag_names(uint32_t f) {
    static const std::pair<uint32_t, const char*> names[] = {
        {FOVEA_SEAT_ENABLED, "enabled"}, {FOVEA_SEAT_HOMED, "homed"}, {FOVEA_SEAT_FAULT, "fault"},
        {FOVEA_SEAT_LIMIT, "limit"}, {FOVEA_SEAT_WATCHDOG, "watchdog"}, {FOVEA_SEAT_ESTOP, "estop"},
        {FOVEA_SEAT_CONTROLLED, "controlled"}, {FOVEA_SEAT_MOVING, "moving"}, {FOVEA_SEAT_COMM_LOSS, "comm_loss"}};
    std::string out;
    for (auto& [bit, n] : names)
        if (f & bit) out += (out.empty() ? "" : "|") + std::string(n);
    return out.empty() ? "-" : out;
}

nlohmann::json record_json(uint32_t, const void* rec) {
    auto& h = *static_cast<const fovea_record_header*>(rec);
    json j = header(h);
    switch (h.type) { // by the record's own type: any stream, classic or not
    case FOVEA_REC_GAZE:
    case FOVEA_REC_GAZE_FILTERED: {
        auto& g = *static_cast<const fovea_gaze_sample*>(rec);
        j["left"] = eye(g.eye[0]);
        j["right"] = eye(g.eye[1]);
        j["source_seq"] = g.source_seq;
        break;
    }
    case FOVEA_REC_GAZE_3D: {
        auto& g = *static_cast<const fovea_gaze3d*>(rec);
        j["origin_m"] = {vec3(g.origin[0]), vec3(g.origin[1])};
        j["dir"] = {vec3(g.dir[0]), vec3(g.dir[1])};
        j["point_m"] = vec3(g.point);
        j["point_world_m"] = vec3(g.point_world);
        j["miss_m"] = num(g.miss_m);
        j["depth_m"] = num(g.depth_m);
        j["vergence_deg"] = num(g.vergence_deg);
        j["quality"] = num(g.quality);
        j["method"] = g.method;
        j["source_seq"] = g.source_seq;
        break;
    }
    case FOVEA_REC_HEAD_POSE:
    case FOVEA_REC_HEAD_WORLD: {
        auto& p = *static_cast<const fovea_head_pose*>(rec);
        j["position_m"] = vec3(p.position_m);
        j["orientation_wxyz"] = {num(p.orientation[0]), num(p.orientation[1]), num(p.orientation[2]),
                                 num(p.orientation[3])};
        j["sensor"] = p.sensor;
        break;
    }
    case FOVEA_REC_EVENT: {
        auto& e = *static_cast<const fovea_event*>(rec);
        j["event_type"] = e.event_type;
        j["phase"] = e.phase;
        j["eye"] = e.eye;
        j["onset_ns"] = e.onset_ns;
        j["offset_ns"] = e.offset_ns == FOVEA_TIME_NONE ? json(nullptr) : json(e.offset_ns);
        j["amplitude_deg"] = num(e.amplitude_deg);
        j["peak_velocity_dps"] = num(e.peak_velocity_dps);
        j["duration_ms"] = num(e.duration_ms);
        j["centroid_norm"] = {num(e.centroid_x_norm), num(e.centroid_y_norm)};
        j["centroid_px"] = {num(e.centroid_x_px), num(e.centroid_y_px)};
        break;
    }
    case FOVEA_REC_METRICS: {
        auto& m = *static_cast<const fovea_metrics*>(rec);
        j["window_ns"] = m.window_ns;
        j["valid"] = m.valid;
        j["concentration"] = num(m.concentration);
        j["fixation_rate_hz"] = num(m.fixation_rate_hz);
        j["fixation_mean_ms"] = num(m.fixation_mean_ms);
        j["saccade_amplitude_deg"] = num(m.saccade_amplitude_deg);
        j["dwell_ms"] = num(m.dwell_ms);
        j["coefficient_k"] = num(m.coefficient_k);
        j["ipa_hz"] = num(m.ipa_hz);
        j["lhipa"] = num(m.lhipa);
        j["pupil_mm"] = num(m.pupil_mm);
        break;
    }
    case FOVEA_REC_DEVICE_STATUS: {
        auto& s = *static_cast<const fovea_device_status*>(rec);
        j["state"] = s.state;
        j["capabilities"] = s.capabilities;
        j["nominal_rate_hz"] = num(s.nominal_rate_hz);
        j["measured_rate_hz"] = num(s.measured_rate_hz);
        j["lag_ns"] = s.lag_ns;
        j["error_code"] = s.error_code;
        j["name"] = std::string(s.name, strnlen(s.name, sizeof s.name));
        j["message"] = std::string(s.message, strnlen(s.message, sizeof s.message));
        break;
    }
    case FOVEA_REC_GAZE_PREDICTION: {
        auto& p = *static_cast<const fovea_gaze_prediction*>(rec);
        auto t = [](int64_t v) { return v == FOVEA_TIME_NONE ? json(nullptr) : json(v); };
        j["valid"] = p.valid;
        j["phase"] = p.phase;
        j["t0_ns"] = t(p.t0_ns);
        j["x_px"] = num(p.x_px);
        j["y_px"] = num(p.y_px);
        j["vx_px_s"] = num(p.vx_px_s);
        j["vy_px_s"] = num(p.vy_px_s);
        j["saccade_onset_ns"] = t(p.saccade_onset_ns);
        j["landing_ns"] = t(p.landing_ns);
        j["landing_px"] = {num(p.landing_x_px), num(p.landing_y_px)};
        j["confidence"] = num(p.confidence);
        break;
    }
    case FOVEA_REC_SEAT_STATE: {
        auto& s = *static_cast<const fovea_seat_state*>(rec);
        j["flags"] = s.flags;
        j["flag_names"] = seat_flag_names(s.flags);
        j["fault_code"] = s.fault_code;
        j["command_seq"] = s.command_seq;
        j["pitch_deg"] = num(s.pitch_deg);
        j["roll_deg"] = num(s.roll_deg);
        j["pitch_rate_dps"] = num(s.pitch_rate_dps);
        j["roll_rate_dps"] = num(s.roll_rate_dps);
        j["cmd_pitch_deg"] = num(s.cmd_pitch_deg);
        j["cmd_roll_deg"] = num(s.cmd_roll_deg);
        j["cmd_pitch_rate_dps"] = num(s.cmd_pitch_rate_dps);
        j["cmd_roll_rate_dps"] = num(s.cmd_roll_rate_dps);
        break;
    }
    default: return nullptr;
    }
    return j;
}

std::string record_line(uint32_t stream, const void* rec) {
    auto& h = *static_cast<const fovea_record_header*>(rec);
    std::string head = fmt::format("{:>8} {:12.6f}", h.seq, double(h.t_host_ns) * 1e-9);
    switch (h.type) {
    case FOVEA_REC_GAZE:
    case FOVEA_REC_GAZE_FILTERED: {
        auto& g = *static_cast<const fovea_gaze_sample*>(rec);
        return fmt::format("{} {:<8} L{} R{} pupil {:.2f}/{:.2f} mm", head,
                           h.type == FOVEA_REC_GAZE ? "raw" : "filtered", eye_text(g.eye[0]),
                           eye_text(g.eye[1]), g.eye[0].pupil_mm, g.eye[1].pupil_mm);
    }
    case FOVEA_REC_DEVICE_STATUS: {
        auto& s = *static_cast<const fovea_device_status*>(rec);
        return fmt::format("{} device {} state {} {}", head, s.name, s.state, s.message);
    }
    case FOVEA_REC_SEAT_STATE: {
        auto& s = *static_cast<const fovea_seat_state*>(rec);
        return fmt::format("{} seat pitch {:6.2f} roll {:6.2f} deg (cmd {:6.2f} {:6.2f}, {:6.1f} {:6.1f} deg/s) {}{}",
                           head, s.pitch_deg, s.roll_deg, s.cmd_pitch_deg, s.cmd_roll_deg, s.cmd_pitch_rate_dps,
                           s.cmd_roll_rate_dps, seat_flag_names(s.flags),
                           s.fault_code ? fmt::format(" fault {:#x}", s.fault_code) : std::string());
    }
    default: {
        json j = record_json(stream, rec);
        return head + (j.is_null() ? fmt::format(" type {} ({} bytes, not known here)", h.type, h.size) : " " + j.dump());
    }
    }
}

} // namespace fovea::cli

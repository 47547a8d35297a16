#include "calibration_service.h"

#include <cmath>

#include <fmt/format.h>

#include "fovea_ring.h"
#include "graph/stage_params.h"
#include "request_fields.h"
#include "segment.h"

namespace fovea {

void CalibrationMap::set(const PolyMap& left, const PolyMap& right, const Screen& screen) {
    const Maps m{{left, right}, screen};
    fovea_ring_write_slot(&slot_.lock, writes_, &m, sizeof m);
    published_.store(++writes_, std::memory_order_release);
    active_.store(left.valid || right.valid, std::memory_order_release);
}

void CalibrationMap::clear() { active_.store(false, std::memory_order_release); }

bool CalibrationMap::read(Maps& out) const {
    for (int tries = 0; tries < 100; ++tries) {
        const uint64_t n = published_.load(std::memory_order_acquire);
        if (n == 0) return false;
        if (fovea_ring_read_slot(&slot_.lock, n - 1, &out, sizeof out) == FOVEA_RING_OK) return true;
    }
    return false; // a writer kept us out: publish this sample unmapped
}

nlohmann::json CalibrationMap::describe() const {
    nlohmann::json out{{"active", active()}, {"by", "fovea"}};
    Maps m;
    if (!active() || !read(m)) return out;
    const char* names[2] = {"left", "right"};
    for (int e = 0; e < 2; ++e) {
        const PolyMap& p = m.eye[e];
        if (!p.valid) continue;
        out["eyes"][names[e]] = {{"ax", p.ax}, {"ay", p.ay}, {"cx", p.cx}, {"cy", p.cy}, {"sx", p.sx},
                                 {"sy", p.sy}, {"degrees", p.degrees}};
    }
    return out;
}

void CalibrationMap::apply(fovea_gaze_sample& s) const {
    if (!active()) return;
    Maps m;
    if (!read(m)) return;
    for (int e = 0; e < 2; ++e) {
        fovea_eye& eye = s.eye[e];
        if (!m.eye[e].valid || !(eye.valid & FOVEA_EYE_RAW)) continue;
        double x, y;
        if (m.eye[e].map(eye.raw[0], eye.raw[1], x, y)) {
            eye.x_px = float(x);
            eye.y_px = float(y);
            eye.x_norm = float(x / m.screen.width_px);
            eye.y_norm = float(y / m.screen.height_px);
            eye.valid |= FOVEA_EYE_GAZE;
        } else {
            eye.valid &= ~FOVEA_EYE_GAZE; // raw outside the fitted range
        }
    }
}

namespace {

using nlohmann::json;

json error(std::string m) { return {{"ok", false}, {"error", std::move(m)}}; }

// "host" (CLOCK_MONOTONIC) or "device": the clock a window's times are on.
bool on_device_clock(const json& req) {
    const std::string clock = fields::text(req, "clock", "host");
    if (clock != "host" && clock != "device") throw fields::BadField("\"clock\" must be \"host\" or \"device\"");
    return clock == "device";
}

constexpr size_t kMinSamples = 10;
const char* kEye[2] = {"left", "right"};

} // namespace

std::vector<fovea_gaze_sample> CalibrationService::window(int64_t from, int64_t to, bool device_clock) const {
    const fovea_stream_desc& d = seg_.stream(FOVEA_STREAM_GAZE);
    uint64_t end = fovea_ring_write_seq(&d);
    uint64_t begin = end > d.slot_count ? end - d.slot_count : 0;
    std::vector<fovea_gaze_sample> out;
    for (uint64_t q = end; q-- > begin;) { // newest first: stop once before the window
        fovea_gaze_sample g;
        if (fovea_ring_read(seg_.base(), &d, q, &g, sizeof g) != FOVEA_RING_OK) break;
        int64_t t = device_clock ? g.h.t_device_ns : g.h.t_host_ns;
        if (t == FOVEA_TIME_NONE) break;
        if (t < from) break;
        if (t <= to) out.push_back(g);
    }
    return out;
}

json CalibrationService::add(Session& s, const json& req, bool calibration) {
    const double x = fields::number(req, "x"), y = fields::number(req, "y");
    const int64_t from = fields::nanoseconds(req, "from_ns"), to = fields::nanoseconds(req, "to_ns");
    const bool device_clock = on_device_clock(req);
    if (to <= from) return error("\"to_ns\" must be after \"from_ns\"");
    auto samples = window(from, to, device_clock);
    if (samples.empty())
        return error(fmt::format("no samples between {} and {} ns ({} clock): the window is in the future, or older "
                                 "than the gaze ring holds", from, to, device_clock ? "device" : "host"));
    const double tx = x * screen_.width_px, ty = y * screen_.height_px;
    json counts = json::object();
    for (int e = 0; e < 2; ++e) {
        TargetSampler ts(0); // the window already excludes the settling time
        ts.begin(tx, ty, from);
        const uint32_t need = calibration ? FOVEA_EYE_RAW : FOVEA_EYE_GAZE;
        for (auto it = samples.rbegin(); it != samples.rend(); ++it) {
            const fovea_eye& eye = it->eye[e];
            if (!(eye.valid & need)) continue;
            int64_t t = device_clock ? it->h.t_device_ns : it->h.t_host_ns;
            if (calibration) ts.push(t, eye.raw[0], eye.raw[1]);
            else ts.push(t, eye.x_px, eye.y_px);
        }
        counts[kEye[e]] = ts.count();
        if (ts.count() < kMinSamples) continue; // this eye sits the target out
        if (calibration) s.cal[e].push_back(ts.calibration_target());
        else s.val[e].push_back(ts.validation_target());
    }
    (calibration ? s.cal_targets : s.val_targets).push_back({x, y});
    return {{"ok", true}, {"target", (calibration ? s.cal_targets : s.val_targets).size() - 1}, {"samples", counts}};
}

json CalibrationService::compute_calibration(Session& s, bool apply) {
    CalibrationParams p;
    p.geometry = screen_;
    json eyes = json::object();
    PolyMap maps[2];
    bool any = false;
    for (int e = 0; e < 2; ++e) {
        if (s.cal[e].empty()) continue;
        CalibrationResult r = fit_calibration(s.cal[e], p);
        json j = {{"ok", r.ok}, {"targets", s.cal[e].size()}};
        if (!r.ok) j["error"] = r.error;
        else {
            j["condition"] = r.condition;
            j["residual_mean_deg"] = r.residual_mean_deg;
            j["residual_max_deg"] = r.residual_max_deg;
            j["residual_deg"] = r.residual_deg;
            j["dropped"] = r.dropped;
            maps[e] = r.map;
            any = true;
        }
        eyes[kEye[e]] = j;
    }
    if (!any) return error("no eye could be calibrated: " + eyes.dump());
    if (apply) map_.set(maps[0], maps[1], screen_);
    return {{"ok", true}, {"eyes", eyes}, {"applied", apply}};
}

json CalibrationService::compute_validation(Session& s) {
    json eyes = json::object();
    for (int e = 0; e < 2; ++e) {
        if (s.val[e].empty()) continue;
        ValidationReport r = validate(s.val[e], screen_);
        json j = {{"ok", r.ok}};
        if (!r.ok) j["error"] = r.error;
        else {
            json per = json::array();
            for (auto& t : r.targets)
                per.push_back({{"accuracy_deg", t.accuracy_deg}, {"rms_s2s_deg", t.rms_s2s_deg}, {"sd_deg", t.sd_deg},
                               {"samples", t.samples}});
            j["accuracy_mean_deg"] = r.accuracy_mean_deg;
            j["accuracy_max_deg"] = r.accuracy_max_deg;
            j["rms_s2s_mean_deg"] = r.rms_s2s_mean_deg;
            j["sd_mean_deg"] = r.sd_mean_deg;
            j["grade"] = r.grade;
            j["targets"] = per;
        }
        eyes[kEye[e]] = j;
    }
    if (eyes.empty()) return error("no validation targets with gaze samples");
    return {{"ok", true}, {"eyes", eyes}, {"calibrated_by_fovea", map_.active()}};
}

json CalibrationService::handle(int fd, const json& req) {
    const bool calibration = req["cmd"] == "calibrate";
    Session& s = sessions_[fd];
    std::string action; // not a string: answered with the list of actions below
    if (req.contains("action") && req["action"].is_string()) action = req["action"].get<std::string>();
    try {
        if (action == "add") return add(s, req, calibration);
        if (action == "compute")
            return calibration ? compute_calibration(s, fields::flag(req, "apply", false)) : compute_validation(s);
        if (action == "reset") {
            s = Session{};
            return {{"ok", true}};
        }
        if (calibration && action == "clear") {
            map_.clear();
            return {{"ok", true}, {"active", false}};
        }
        if (calibration && action == "status") return {{"ok", true}, {"active", map_.active()}};
    } catch (const std::exception& e) {
        return error(e.what());
    }
    return error(fmt::format("\"action\" must be add, compute, reset{}", calibration ? ", clear or status" : ""));
}

} // namespace fovea

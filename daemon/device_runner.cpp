#include "device_runner.h"

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "calibration.h"
#include "device_loop.h"
#include "foundation/clock.h"
#include "graph/stage_graph.h"
#include "log.h"
#include "segment.h"

namespace fovea {

void StatusPublisher::publish(fovea_device_status& st) {
    std::lock_guard lk(mu_);
    seg_.publish(FOVEA_STREAM_DEVICE_STATUS, &st);
}

DeviceRunner::DeviceRunner(std::string name, std::string driver, uint16_t id,
                           std::unique_ptr<Adaptor> a, Segment& seg, StageGraph& graph,
                           StatusPublisher& status, const CalibrationMap* calib)
    : name_(std::move(name)), driver_(std::move(driver)), id_(id), adaptor_(std::move(a)),
      caps_(adaptor_->capabilities()), seg_(seg), graph_(graph), status_pub_(status), calib_(calib) {}

DeviceRunner::~DeviceRunner() { stop(); }

void DeviceRunner::start() {
    stop_ = false;
    thread_ = std::thread([this] { loop(); });
}

void DeviceRunner::stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
}

// The open/run/backoff rules live in adaptors/common/device_loop (shared
// with fovea-sim's regression harness); this adds the daemon's side: the
// capabilities refresh, the loss counter and the log.
void DeviceRunner::loop() {
    struct Observer final : DeviceLoopObserver {
        DeviceRunner& r;
        explicit Observer(DeviceRunner& x) : r(x) {}
        uint64_t delivered() const override { return r.samples_.load(std::memory_order_relaxed); }
        void opened() override { // some devices tell what they are only once open (Flock model, HID rate)
            std::lock_guard lk(r.info_mu_);
            r.caps_ = r.adaptor_->capabilities();
        }
        void retrying(Failure f, uint32_t, std::string_view what, int64_t delay) override {
            if (f == Failure::Device) {
                r.losses_.fetch_add(1);
                log_warn("device {}: {} (retrying in {} ms)", r.name_, what, delay / 1'000'000);
            } else {
                log_error("device {}: unexpected error: {} (retrying in {} ms)", r.name_, what, delay / 1'000'000);
            }
        }
    } obs(*this);
    run_device_loop(*adaptor_, *this, stop_, obs);
}

void DeviceRunner::gaze(fovea_gaze_sample& s) {
    s.h.type = FOVEA_REC_GAZE;
    s.h.size = sizeof s;
    s.h.device_id = id_;
    if (calib_) calib_->apply(s); // the first stage: raw measure -> screen, when calibrated by Fovea
    seg_.publish(FOVEA_STREAM_GAZE, &s);
    graph_.feed(FOVEA_STREAM_GAZE, &s);
    samples_.fetch_add(1, std::memory_order_relaxed);
    pipeline_ns_.record(mono_ns() - s.h.t_host_ns); // what the daemon adds after the read
}

void DeviceRunner::head_pose(fovea_head_pose& p) {
    p.h.type = FOVEA_REC_HEAD_POSE;
    p.h.size = sizeof p;
    p.h.device_id = id_;
    seg_.publish(FOVEA_STREAM_HEAD_POSE, &p);
    samples_.fetch_add(1, std::memory_order_relaxed);
}

void DeviceRunner::status(fovea_device_state state, uint32_t code, std::string_view msg) {
    uint32_t prev = state_.exchange(state);
    error_code_ = code;
    {
        std::lock_guard lk(info_mu_);
        if (prev == uint32_t(state) && message_ == msg) return; // not a change
        message_ = std::string(msg);
    }
    uint32_t src = (caps_.flags & FOVEA_CAP_HEAD_POSE) ? FOVEA_STREAM_HEAD_POSE : FOVEA_STREAM_GAZE;
    __atomic_store_n(&seg_.stream(fovea_stream_id(src)).flags,
                     state == FOVEA_DEV_STREAMING ? FOVEA_STREAM_ACTIVE : 0u, __ATOMIC_RELEASE);
    fovea_device_status st{};
    st.h.type = FOVEA_REC_DEVICE_STATUS;
    st.h.size = sizeof st;
    st.h.device_id = id_;
    st.h.t_host_ns = mono_ns();
    st.h.t_device_ns = FOVEA_TIME_NONE;
    st.state = state;
    st.capabilities = caps_.flags;
    st.nominal_rate_hz = float(caps_.nominal_rate_hz);
    {
        std::lock_guard lk(info_mu_);
        st.measured_rate_hz = float(measured_hz_);
    }
    st.lag_ns = caps_.lag_ns;
    st.error_code = code;
    std::snprintf(st.name, sizeof st.name, "%s", name_.c_str());
    std::snprintf(st.message, sizeof st.message, "%.*s", int(msg.size()), msg.data());
    status_pub_.publish(st);
}

void DeviceRunner::tick(int64_t now) {
    uint64_t n = samples_.load(std::memory_order_relaxed);
    std::lock_guard lk(info_mu_);
    if (last_tick_ && now > last_tick_) measured_hz_ = double(n - last_samples_) * 1e9 / double(now - last_tick_);
    last_tick_ = now;
    last_samples_ = n;
}

namespace {
nlohmann::json cap_names(uint32_t f) {
    static const std::pair<uint32_t, const char*> names[] = {
        {FOVEA_CAP_GAZE, "gaze"}, {FOVEA_CAP_BINOCULAR, "binocular"}, {FOVEA_CAP_PUPIL, "pupil"},
        {FOVEA_CAP_EYE_POSITION, "eye_position"}, {FOVEA_CAP_EYE_DISTANCE, "eye_distance"},
        {FOVEA_CAP_DEVICE_TIME, "device_time"}, {FOVEA_CAP_HEAD_POSE, "head_pose"},
        {FOVEA_CAP_RAW_MEASURE, "raw_measure"}, {FOVEA_CAP_CALIBRATION, "calibration"},
        {FOVEA_CAP_ACTUATOR, "actuator"}};
    nlohmann::json out = nlohmann::json::array();
    for (auto& [bit, n] : names)
        if (f & bit) out.push_back(n);
    return out;
}
const char* state_name(uint32_t s) {
    switch (s) {
    case FOVEA_DEV_ABSENT: return "absent";
    case FOVEA_DEV_OPENING: return "opening";
    case FOVEA_DEV_STREAMING: return "streaming";
    case FOVEA_DEV_LOST: return "lost";
    case FOVEA_DEV_STOPPED: return "stopped";
    case FOVEA_DEV_ERROR: return "error";
    default: return "unknown";
    }
}
} // namespace

nlohmann::json DeviceRunner::describe() const {
    std::lock_guard lk(info_mu_);
    return {{"name", name_},
            {"driver", driver_},
            {"id", id_},
            {"state", state_name(state_.load())},
            {"model", caps_.model},
            {"capabilities", cap_names(caps_.flags)},
            {"nominal_rate_hz", caps_.nominal_rate_hz},
            {"measured_rate_hz", std::round(measured_hz_ * 10) / 10},
            {"lag_ns", caps_.lag_ns},
            {"samples", samples_.load()},
            {"losses", losses_.load()},
            {"error_code", error_code_.load()},
            {"message", message_},
            {"pipeline_hist", pipeline_ns_.json()}};
}

} // namespace fovea

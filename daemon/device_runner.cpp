#include "device_runner.h"

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "calibration_service.h"
#include "device_loop.h"
#include "foundation/clock.h"
#include "foundation/thread_name.h"
#include "graph/stage_graph.h"
#include "log.h"
#include "seat/seat_link.h"
#include "seat/seat_ticker.h"
#include "segment.h"

namespace fovea {

void StatusPublisher::publish(fovea_device_status& st) {
    std::lock_guard lk(mu_);
    seg_.publish(FOVEA_STREAM_DEVICE_STATUS, &st);
}

DeviceRunner::DeviceRunner(BuiltDevice d, Segment& seg, StageGraph& graph, StatusPublisher& status,
                           const CalibrationMap* calib)
    : name_(d.entry->name), driver_(d.entry->driver), id_(d.id), adaptor_(std::move(d.adaptor)), caps_(d.caps),
      declared_(d.caps), route_(std::move(d.route)), seg_(seg), graph_(graph), status_pub_(status), calib_(calib) {
    if (d.seat && route_.seat_output >= 0) {
        seat_ = std::make_unique<SeatLink>(*d.seat, seat_axes(declared_));
        seat_->output = uint32_t(route_.seat_output);
        ticker_ = std::make_unique<SeatTicker>(*seat_, uint32_t(declared_.axes.size()));
        seat_->setpoint[0] = d.seat->axis[0].neutral;
        seat_->setpoint[1] = d.seat->axis[1].neutral;
    }
}

DeviceRunner::~DeviceRunner() { stop(); }

void DeviceRunner::start() {
    stop_ = false;
    thread_ = std::thread([this] {
        set_thread_name("dev:" + name()); // "dev:eye": one per device, for top -H and pinning
        loop();
    });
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
    if (route_.gaze == kNoStream) return; // not an eye source: nowhere to go
    s.h.device_id = id_;
    if (calib_) calib_->apply(s); // the first stage: raw measure -> screen, when calibrated by Fovea
    seg_.commit(route_.gaze, &s);
    visible_ns_.record(mono_ns() - s.h.t_host_ns); // in the ring: a spinning reader has it now
    seg_.notify(route_.gaze, s.h.t_host_ns);        // the wakes of sleeping readers
    graph_.feed(route_.gaze, &s);
    samples_.fetch_add(1, std::memory_order_relaxed);
    pipeline_ns_.record(mono_ns() - s.h.t_host_ns); // what the daemon adds after the read
}

void DeviceRunner::head_pose(fovea_head_pose& p) {
    if (route_.head == kNoStream) return;
    p.h.device_id = id_;
    seg_.publish(route_.head, &p);
    graph_.feed(route_.head, &p);
    samples_.fetch_add(1, std::memory_order_relaxed);
}

void DeviceRunner::publish(uint32_t output, void* record) {
    if (output >= route_.outputs.size()) return; // an output it did not declare
    static_cast<fovea_record_header*>(record)->device_id = id_;
    if (ticker_ && output == seat_->output) ticker_->overlay(*static_cast<fovea_seat_state*>(record));
    seg_.publish(route_.outputs[output], record);
    graph_.feed(route_.outputs[output], record);
    samples_.fetch_add(1, std::memory_order_relaxed);
}

bool DeviceRunner::submit(const DeviceCommand& c) { return commands_.push(c); }

bool DeviceRunner::next_command(DeviceCommand& c) {
    if (commands_.pop(c)) return true;
    return ticker_ && ticker_->next(c);
}

void DeviceRunner::device_message(std::string_view line) {
    std::lock_guard lk(msg_mu_);
    if (messages_.size() == kMaxMessages) messages_.pop_front(), messages_dropped_.fetch_add(1);
    messages_.emplace_back(line);
}

std::vector<std::string> DeviceRunner::take_messages(size_t max) {
    std::lock_guard lk(msg_mu_);
    std::vector<std::string> out;
    while (out.size() < max && !messages_.empty()) {
        out.push_back(std::move(messages_.front()));
        messages_.pop_front();
    }
    return out;
}

void DeviceRunner::mark_streams(bool active) {
    const uint32_t f = active ? FOVEA_STREAM_ACTIVE : 0u;
    for (StreamId id : {route_.gaze, route_.head})
        if (id != kNoStream) __atomic_store_n(&seg_.stream(id).flags, f, __ATOMIC_RELEASE);
    for (StreamId id : route_.outputs) __atomic_store_n(&seg_.stream(id).flags, f, __ATOMIC_RELEASE);
}

void DeviceRunner::status(fovea_device_state state, uint32_t code, std::string_view msg) {
    if (state == FOVEA_DEV_OPENING) { // commands queued before a loss must not act on the new connection
        DeviceCommand stale;
        while (commands_.pop(stale)) {}
        if (ticker_) ticker_->restart(); // a reconnected seat: start again from its measured attitude
    }
    uint32_t prev = state_.exchange(state);
    error_code_ = code;
    {
        std::lock_guard lk(info_mu_);
        if (prev == uint32_t(state) && message_ == msg) return; // not a change
        message_ = std::string(msg);
    }
    mark_streams(state == FOVEA_DEV_STREAMING);
    fovea_device_status st{};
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
    nlohmann::json streams = nlohmann::json::array();
    for (StreamId id : {route_.gaze, route_.head})
        if (id != kNoStream) streams.push_back(seg_.spec(id).name);
    for (StreamId id : route_.outputs) streams.push_back(seg_.spec(id).name);
    nlohmann::json axes = nlohmann::json::array();
    for (const AxisSpec& a : declared_.axes)
        axes.push_back({{"name", a.name}, {"unit", a.unit}, {"min", a.min}, {"max", a.max},
                        {"max_rate", a.max_rate}, {"neutral", a.neutral}});
    nlohmann::json commands = nlohmann::json::array();
    if (declared_.roles.has(kRoleActuator)) commands = {"set_target", "stop", "neutral", "release"};
    if (seat_) for (const char* op : {"acquire", "burst", "cue"}) commands.push_back(op);
    if (declared_.text_commands) commands.push_back("text");
    std::lock_guard lk(info_mu_);
    return {{"name", name_},
            {"driver", driver_},
            {"id", id_},
            {"roles", role_names(declared_.roles)},
            {"primary", route_.primary_eye || route_.primary_head || route_.primary_seat},
            {"streams", streams},
            {"axes", axes},
            {"commands", commands},
            {"messages_dropped", messages_dropped_.load()},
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
            {"pipeline_hist", pipeline_ns_.json()},
            {"visible_hist", visible_ns_.json()}};
}

} // namespace fovea

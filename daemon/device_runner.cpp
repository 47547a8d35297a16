#include "device_runner.h"

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "calibration_service.h"
#include "device_loop.h"
#include "foundation/clock.h"
#include "graph/stage_graph.h"
#include "log.h"
#include "seat/seat_link.h"
#include "seat/seat_shaper.h"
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
        shaper_ = std::make_unique<SeatShaper>(*d.seat);
        seat_->setpoint[0] = d.seat->axis[0].neutral;
        seat_->setpoint[1] = d.seat->axis[1].neutral;
    }
}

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
    if (route_.gaze == kNoStream) return; // not an eye source: nowhere to go
    s.h.device_id = id_;
    if (calib_) calib_->apply(s); // the first stage: raw measure -> screen, when calibrated by Fovea
    seg_.publish(route_.gaze, &s);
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
    if (seat_ && output == seat_->output) seat_overlay(record);
    seg_.publish(route_.outputs[output], record);
    graph_.feed(route_.outputs[output], record);
    samples_.fetch_add(1, std::memory_order_relaxed);
}

bool DeviceRunner::submit(const DeviceCommand& c) { return commands_.push(c); }

bool DeviceRunner::next_command(DeviceCommand& c) {
    if (commands_.pop(c)) return true;
    return seat_ && seat_next(c);
}

// One setpoint per device tick: the driver drains next_command() until it
// returns false each cycle; the call after a setpoint answers false.
bool DeviceRunner::seat_next(DeviceCommand& c) {
    if (seat_emitted_) {
        seat_emitted_ = false;
        return false;
    }
    SeatLink& link = *seat_;
    SeatShaper& sh = *shaper_;
    const int64_t now = mono_ns();
    if (!seat_started_) {
        // Start from where the seat is: its first measured attitude, or
        // neutral when none comes within half a second (no feedback).
        if (!seat_wait_since_ns_) seat_wait_since_ns_ = now;
        const bool measured = std::isfinite(measured_[0]) && std::isfinite(measured_[1]);
        if (!measured && now - seat_wait_since_ns_ < 500'000'000) return false;
        if (measured) sh.reset(measured_[0], measured_[1]);
        else sh.reset(link.cfg.axis[0].neutral, link.cfg.axis[1].neutral);
        seat_started_ = true;
        seat_last_ns_ = now;
        seat_epoch_ = link.neutral_epoch.load();
        SeatIntent in;
        while (link.intents.pop(in)) {} // nothing meant for a seat we did not know the attitude of
        link.take_latest(in, seat_latest_seen_);
        link.shaping.store(true);
    }
    const double dt = std::clamp(double(now - seat_last_ns_) * 1e-9, 0.0, 0.1);
    seat_last_ns_ = now;
    const uint64_t epoch = link.neutral_epoch.load();
    if (epoch != seat_epoch_) { // watchdog, vanished controller, release or shutdown
        seat_epoch_ = epoch;
        SeatIntent n;
        n.kind = SeatIntent::Neutral;
        n.seq = link.neutral_seq.load();
        sh.apply(n);
    }
    // Queued intents and the newest streamed one, in command order; those of
    // an older epoch were voided by a neutral.
    SeatIntent in, streamed;
    const bool have_streamed = link.take_latest(streamed, seat_latest_seen_) && streamed.epoch == epoch;
    bool streamed_done = !have_streamed;
    while (link.intents.pop(in)) {
        if (in.epoch != epoch) continue;
        if (!streamed_done && streamed.seq < in.seq) sh.apply(streamed), streamed_done = true;
        sh.apply(in);
    }
    if (!streamed_done) sh.apply(streamed);
    sh.step(dt);
    c = DeviceCommand{};
    c.op = DeviceCommand::SetTarget;
    c.axis_count = uint32_t(declared_.axes.size());
    c.seq = sh.seq();
    c.target[link.axes.pitch] = sh.pos(0);
    c.target[link.axes.roll] = sh.pos(1);
    link.setpoint[0].store(sh.pos(0), std::memory_order_relaxed);
    link.setpoint[1].store(sh.pos(1), std::memory_order_relaxed);
    link.at_neutral.store(sh.at_neutral(), std::memory_order_release);
    seat_emitted_ = true;
    return true;
}

void DeviceRunner::seat_overlay(void* record) {
    auto& st = *static_cast<fovea_seat_state*>(record);
    measured_[0] = st.pitch_deg;
    measured_[1] = st.roll_deg;
    if (!seat_started_) return; // not shaping yet: the device's own view
    const SeatShaper& sh = *shaper_;
    uint32_t f = st.flags & ~uint32_t(FOVEA_SEAT_CONTROLLED | FOVEA_SEAT_WATCHDOG);
    f |= seat_->daemon_flags.load(std::memory_order_relaxed);
    if (sh.moving()) f |= FOVEA_SEAT_MOVING;
    st.flags = f;
    st.command_seq = sh.seq();
    st.cmd_pitch_deg = float(sh.pos(0));
    st.cmd_roll_deg = float(sh.pos(1));
    st.cmd_pitch_rate_dps = float(sh.vel(0));
    st.cmd_roll_rate_dps = float(sh.vel(1));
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
        if (seat_) { // a reconnected seat: start again from its measured attitude
            seat_started_ = false;
            seat_wait_since_ns_ = 0;
            measured_[0] = measured_[1] = NAN;
            seat_->shaping.store(false);
        }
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
            {"pipeline_hist", pipeline_ns_.json()}};
}

} // namespace fovea

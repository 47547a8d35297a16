#include "daemon.h"

#include <signal.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <set>

#include "foundation/clock.h"
#include "device_set.h"
#include "fovea_names.h"
#include "graph/events_node.h"
#include "graph/predict_node.h"
#include "graph/filter_node.h"
#include "graph/gaze3d_node.h"
#include "graph/head_world_node.h"
#include "log.h"

#ifndef FOVEA_VERSION
#define FOVEA_VERSION "0.0.0"
#endif

namespace fovea {

namespace {

nlohmann::json error(std::string m) { return {{"ok", false}, {"error", std::move(m)}}; }

} // namespace

DaemonConfig Daemon::load(const std::string& path) {
    return path.empty() ? parse_config("", "<built-in defaults>") : load_config(path);
}

sigset_t daemon_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    return set;
}

void block_daemon_signals() {
    const sigset_t set = daemon_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

Daemon::Daemon(DaemonOptions opt)
    : opt_(std::move(opt)), cfg_(load(opt_.config_path)), lock_(opt_.runtime_dir), access_(cfg_.access) {
    DevicePlan plan = build_devices(cfg_); // validates every device before anything starts
    make_streams(plan);
    devices_ = make_runners(plan);
    if (cfg_.udp.enabled) udp_ = std::make_unique<UdpPublisher>(cfg_.udp, *seg_, *graph_, bind_udp_socket(cfg_.udp));

    const sigset_t set = daemon_signals();
    signal_fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
    loop_.add(signal_fd_, EPOLLIN, [this](uint32_t) { on_signal(); });
    seats_ = std::make_unique<SeatService>(loop_);
    router_.set_seats(seats_.get());
    control_ = std::make_unique<ControlServer>(
        loop_, opt_.runtime_dir + "/" FOVEA_CONTROL_SOCKET,
        [this](const nlohmann::json& r, ControlSession& s) { return handle(r, s); },
        [this](ControlSession& s) {
            drop_subscriptions(s);
            calib_->drop_session(s.fd);
            router_.session_closed(s.id);
            seats_->session_closed(s.id);
        },
        next_session_);
    command_ = std::make_unique<CommandServer>(
        loop_, opt_.runtime_dir + "/" FOVEA_COMMAND_SOCKET,
        [this](const fovea_command& c, const Peer& p, uint64_t session) { return router_.execute(c, p, session); },
        [this](uint64_t session) {
            router_.session_closed(session);
            seats_->session_closed(session);
        },
        next_session_);
    router_.set_controller_idle_ns(int64_t(cfg_.daemon.controller_idle_s * 1e9));
    cpu_latency_.set(cfg_.daemon.cpu_wake_latency_us); // last: a configuration refused above holds nothing
}

Daemon::~Daemon() {
    command_.reset();
    control_.reset();
    seats_->all_to_neutral(devices_, "stopping"); // no-op after run() did it
    if (udp_) udp_->stop();
    stop_devices();
    udp_.reset();
    loop_.remove(signal_fd_);
    close(signal_fd_);
}

std::unique_ptr<StageGraph> Daemon::make_graph(const DaemonConfig& cfg, const DevicePlan& plan, Segment& seg) {
    auto g = std::make_unique<StageGraph>(seg);
    for (const BuiltDevice& d : plan.devices) {
        for (StreamId s : {d.route.gaze, d.route.head})
            if (s != kNoStream) g->add_source(s);
        for (StreamId s : d.route.outputs) g->add_source(s);
    }
    for (const DerivedRoute& r : plan.derived) {
        // The primary's nodes keep their 1.0 names; others carry the source's.
        const std::string at = r.gaze == FOVEA_STREAM_GAZE ? "" : "@" + r.source;
        if (r.filtered != kNoStream) g->add(std::make_unique<FilterNode>(cfg, r.gaze, r.filtered, "filter" + at, r.rate_hz));
        if (r.gaze3d != kNoStream)
            g->add(std::make_unique<Gaze3DNode>(cfg, seg, r.gaze, r.head, r.gaze3d, "vergence" + at, r.rate_hz,
                                                r.seat));
        if (r.events != kNoStream || r.metrics != kNoStream)
            g->add(std::make_unique<EventsNode>(cfg, r.gaze, r.events, r.metrics, "events" + at, r.rate_hz));
        if (r.predicted != kNoStream)
            g->add(std::make_unique<PredictNode>(cfg, r.gaze, r.predicted, "predict" + at, r.rate_hz));
    }
    for (const HeadWorldRoute& r : plan.head_world)
        g->add(std::make_unique<HeadWorldNode>(cfg, seg, r.head, r.world,
                                               r.head == FOVEA_STREAM_HEAD_POSE ? "head_world" : "head_world@" + r.source,
                                               r.seat));
    g->seal();
    return g;
}

void Daemon::make_streams(DevicePlan& plan) {
    if (plan.eye_rate_hz > 0) cfg_.eye_rate_hz = plan.eye_rate_hz;
    primary_eye_ = plan.primary_eye;
    primary_head_ = plan.primary_head;
    seg_ = std::make_unique<Segment>(opt_.runtime_dir, plan.streams);
    seg_->set_unannounced_wake_ns(cfg_.shm.unannounced_wake_us * 1000);
    graph_ = make_graph(cfg_, plan, *seg_);
    status_pub_ = std::make_unique<StatusPublisher>(*seg_);
    calib_ = std::make_unique<CalibrationService>(*seg_, calib_map_);
    calib_->set_screen(cfg_.screen);
}

std::vector<std::unique_ptr<DeviceRunner>> Daemon::make_runners(DevicePlan& plan) {
    std::vector<std::unique_ptr<DeviceRunner>> out;
    for (BuiltDevice& d : plan.devices) {
        // Fovea's own calibration maps the primary eye source (the one the
        // calibration service reads from the gaze stream).
        const CalibrationMap* calib = d.route.primary_eye ? &calib_map_ : nullptr;
        out.push_back(std::make_unique<DeviceRunner>(std::move(d), *seg_, *graph_, *status_pub_, calib));
    }
    return out;
}

void Daemon::start_devices() {
    for (auto& d : devices_) d->start();
}

void Daemon::stop_devices() {
    for (auto& d : devices_) d->stop();
}

int Daemon::run() {
    start_devices();
    if (udp_) udp_->start();
    seg_->mark_running(); // the control socket already listens (constructor)
    log_info("running: runtime {} shm {} control {}{}", opt_.runtime_dir, seg_->name(), control_->path(),
             udp_ ? fmt::format(" udp {}:{}", cfg_.udp.bind, udp_->port()) : std::string());
    notify_.ready("running");
    while (running_) {
        loop_.run_once(100);
        tick();
    }
    notify_.stopping();
    log_info("stopping");
    seats_->all_to_neutral(devices_, "stopping", [this] { keep_alive(); }); // SIGTERM: every seat rests at neutral before exit
    return 0;
}

void Daemon::keep_alive() {
    const int64_t now = mono_ns();
    seg_->heartbeat(now);
    notify_.watchdog_tick(now);
}

void Daemon::tick() {
    keep_alive();
    const int64_t now = mono_ns();
    control_->expire(now); // half-written requests and unread answers do not hold slots forever
    command_->expire(now); // nor do unread command replies
    if (now - last_tick_ >= 1'000'000'000) {
        last_tick_ = now;
        for (auto& d : devices_) d->tick(now);
    }
}

void Daemon::on_signal() {
    signalfd_siginfo si;
    while (read(signal_fd_, &si, sizeof si) == ssize_t(sizeof si)) {
        if (si.ssi_signo == SIGHUP) {
            notify_.reloading(true);
            std::string err;
            try {
                err = reload();
            } catch (const std::exception& e) { // the environment (fds, /run) failed a step past the checks
                err = fmt::format("{} (the reload stopped part-way: `fovea status` shows what runs)", e.what());
            }
            notify_.reloading(false);
            if (err.empty()) log_info("configuration reloaded from {}", cfg_.source);
            else log_error("reload failed, keeping the running configuration: {}", err);
        } else {
            running_ = false;
        }
    }
}

namespace {
bool same_rates(const DevicePlan& a, const std::vector<std::unique_ptr<DeviceRunner>>& running) {
    for (const BuiltDevice& d : a.devices)
        for (const auto& r : running)
            if (r->name() == d.entry->name && r->declared().nominal_rate_hz != d.caps.nominal_rate_hz) return false;
    return true;
}
} // namespace

std::string Daemon::reload() {
    DaemonConfig next;
    DevicePlan plan;
    try {
        next = load(opt_.config_path);
        plan = build_devices(next); // a bad device table must not stop the old ones
    } catch (const std::exception& e) {
        return e.what();
    }
    std::vector<StreamSpec> current;
    for (StreamId i = 0; i < seg_->stream_count(); ++i) current.push_back(seg_->spec(i));
    const bool same_set = same_streams(current, plan.streams) && same_rates(plan, devices_);
    // Compared with what runs, not with the previous file: a publisher that
    // could not bind last time is tried again by reloading the same file.
    const bool keep_port = udp_ && next.udp.enabled && next.udp.bind == udp_->config().bind &&
                           next.udp.port == udp_->config().port;
    const bool udp_changed = !keep_port || next.udp.max_subscribers != udp_->config().max_subscribers ||
                             next.udp.max_per_host != udp_->config().max_per_host ||
                             !same_set; // the publisher refers to the old segment's streams
    // A new address is bound before anything stops: a port that cannot be had
    // refuses the reload, and the running publisher keeps its subscribers.
    int udp_sock = -1;
    if (udp_changed && next.udp.enabled && !keep_port) {
        try {
            udp_sock = bind_udp_socket(next.udp);
        } catch (const std::exception& e) {
            return e.what();
        }
    }
    DaemonConfig prev = std::move(cfg_);
    cfg_ = std::move(next);
    if (udp_changed && udp_) { // a kept address keeps its socket; the subscribers must resubscribe
        if (keep_port) udp_sock = udp_->release_socket();
        udp_.reset();
    }
    seats_->all_to_neutral(devices_, "reload", [this] { keep_alive(); });
    seats_->devices_replaced();
    stop_devices();
    router_.devices_replaced();
    access_ = Access(cfg_.access);
    router_.set_controller_idle_ns(int64_t(cfg_.daemon.controller_idle_s * 1e9));
    // A changed value is written to the held descriptor; one that failed before is tried again
    // (an admin may have granted the device since); no key drops the request.
    if (cfg_.daemon.cpu_wake_latency_us != prev.daemon.cpu_wake_latency_us || !cpu_latency_.held())
        cpu_latency_.set(cfg_.daemon.cpu_wake_latency_us);
    if (same_set) {
        if (plan.eye_rate_hz > 0) cfg_.eye_rate_hz = plan.eye_rate_hz;
        graph_->configure(cfg_);
        calib_->set_screen(cfg_.screen);
    } else {
        // A new stream set is a new segment generation: shm readers reattach;
        // declared needs and UDP subscriptions start from zero.
        control_->for_each_session([](ControlSession& s) { s.subscribed.clear(); });
        devices_.clear();
        make_streams(plan);
        log_info("the stream set changed: new segment generation");
    }
    devices_ = make_runners(plan);
    if (udp_sock >= 0) {
        udp_ = std::make_unique<UdpPublisher>(cfg_.udp, *seg_, *graph_, udp_sock);
        udp_->start();
    }
    start_devices();
    if (!same_set) seg_->mark_running();
    return "";
}

nlohmann::json Daemon::handle(const nlohmann::json& req, ControlSession& s) {
    const std::string cmd = req["cmd"];
    static const std::set<std::string, std::less<>> kReader{"ping", "status", "devices", "streams", "subscribe",
                                                            "unsubscribe", "session"};
    static const std::set<std::string, std::less<>> kOperator{"calibrate", "validate", "device", "actuator", "reload"};
    const bool reader_cmd = kReader.count(cmd) != 0, operator_cmd = kOperator.count(cmd) != 0;
    if (!reader_cmd && !operator_cmd)
        return error(fmt::format("unknown cmd \"{}\" (known: ping, status, devices, streams, subscribe, "
                                 "unsubscribe, session, calibrate, validate, device, actuator, reload)", cmd));
    std::string denied = access_.check(cmd, operator_cmd ? Role::Operator : Role::Reader, s.peer);
    if (!denied.empty()) return error(denied);
    if (cmd == "ping") return {{"ok", true}, {"role", role_name(access_.role(s.peer))}};
    if (cmd == "status") return status_json();
    if (cmd == "devices") return {{"ok", true}, {"devices", devices_json()}};
    if (cmd == "streams") return {{"ok", true}, {"streams", streams_json()}};
    // What a recording keeps of this daemon: its configuration as read and the active calibration.
    if (cmd == "session")
        return {{"ok", true},
                {"config", {{"source", cfg_.source}, {"text", cfg_.text}}},
                {"calibration", calib_map_.describe()},
                {"daemon", status_json()["daemon"]}};
    if (cmd == "subscribe") return change_subscription(req, s, true);
    if (cmd == "unsubscribe") return change_subscription(req, s, false);
    if (cmd == "calibrate" || cmd == "validate") return calib_->handle(s.fd, req);
    if (cmd == "device") return router_.text_json(req);
    if (cmd == "actuator") return router_.actuator_json(req, s.peer, s.id);
    std::string err = reload();
    return err.empty() ? nlohmann::json{{"ok", true}} : error("reload failed: " + err);
}

void Daemon::drop_subscriptions(ControlSession& s) {
    for (uint32_t id : s.subscribed) graph_->set_demand(id, -1);
    s.subscribed.clear();
}

nlohmann::json Daemon::change_subscription(const nlohmann::json& req, ControlSession& s, bool on) {
    if (!req.contains("streams") || !req["streams"].is_array() || req["streams"].empty())
        return error("\"streams\" must be a non-empty array of stream names or ids");
    std::vector<StreamId> ids;
    for (const auto& v : req["streams"]) {
        if (v.is_string()) {
            auto id = seg_->find(v.get<std::string>());
            if (!id) return error(fmt::format("unknown stream \"{}\"", v.get<std::string>()));
            ids.push_back(*id);
        } else if (v.is_number_unsigned() && v.get<uint64_t>() < seg_->stream_count()) {
            ids.push_back(v.get<uint32_t>());
        } else {
            return error(fmt::format("bad stream {}", v.dump()));
        }
    }
    for (StreamId id : ids) {
        if (on && s.subscribed.insert(id).second) graph_->set_demand(id, +1);
        else if (!on && s.subscribed.erase(id)) graph_->set_demand(id, -1);
    }
    nlohmann::json names = nlohmann::json::array();
    for (uint32_t id : s.subscribed) names.push_back(seg_->spec(id).name);
    return {{"ok", true}, {"subscribed", names}};
}

nlohmann::json Daemon::streams_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (StreamId id = 0; id < seg_->stream_count(); ++id) {
        const StreamSpec& sp = seg_->spec(id);
        const fovea_stream_desc& d = seg_->stream(id);
        out.push_back({{"id", id},
                       {"name", sp.name},
                       {"record_type", d.record_type},
                       {"record_size", d.record_size},
                       {"slot_count", d.slot_count},
                       {"published", __atomic_load_n(&d.write_seq, __ATOMIC_ACQUIRE)},
                       {"demand", graph_->demand(id)},
                       {"active", (__atomic_load_n(&d.flags, __ATOMIC_ACQUIRE) & FOVEA_STREAM_ACTIVE) != 0}});
    }
    return out;
}

nlohmann::json Daemon::devices_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& d : devices_) {
        out.push_back(d->describe());
        if (d->seat()) out.back()["seat"] = seats_->describe(*d);
    }
    return out;
}

nlohmann::json Daemon::status_json() const {
    const fovea_shm_header& h = seg_->header();
    return {{"ok", true},
            {"daemon",
             {{"version", FOVEA_VERSION},
              {"protocol", FOVEA_PROTOCOL_VERSION},
              {"pid", getpid()},
              {"generation", h.generation},
              {"uptime_s", double(mono_ns() - h.start_ns) * 1e-9},
              {"runtime_dir", opt_.runtime_dir},
              {"config", cfg_.source},
              {"shm", seg_->name()},
              {"command_socket", command_ ? command_->path() : ""},
              {"primary_eye", primary_eye_},
              {"primary_head", primary_head_},
              {"cpu_wake_latency", cpu_latency_.describe()}}},
            {"devices", devices_json()},
            {"streams", streams_json()},
            {"stages", graph_->describe()},
            {"udp", udp_ ? udp_->describe() : nlohmann::json{{"enabled", false}}}};
}

} // namespace fovea

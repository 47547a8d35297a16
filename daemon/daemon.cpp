#include "daemon.h"

#include <signal.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>

#include "clock.h"
#include "device_set.h"
#include "fovea_names.h"
#include "graph/events_node.h"
#include "graph/predict_node.h"
#include "graph/filter_node.h"
#include "graph/gaze3d_node.h"
#include "log.h"

#ifndef FOVEA_VERSION
#define FOVEA_VERSION "0.0.0"
#endif

namespace fovea {

namespace {

// systemd Type=notify readiness, without linking libsystemd.
void sd_notify_ready() {
    const char* path = getenv("NOTIFY_SOCKET");
    if (!path || !*path) return;
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    size_t n = std::min(strlen(path), sizeof a.sun_path - 1);
    std::memcpy(a.sun_path, path, n);
    if (a.sun_path[0] == '@') a.sun_path[0] = 0; // abstract namespace
    int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return;
    const char msg[] = "READY=1";
    sendto(fd, msg, sizeof msg - 1, 0, reinterpret_cast<sockaddr*>(&a),
           socklen_t(offsetof(sockaddr_un, sun_path) + n));
    close(fd);
}

nlohmann::json error(std::string m) { return {{"ok", false}, {"error", std::move(m)}}; }

} // namespace

DaemonConfig Daemon::load(const std::string& path) {
    return path.empty() ? parse_config("", "<built-in defaults>") : load_config(path);
}

Daemon::Daemon(DaemonOptions opt)
    : opt_(std::move(opt)), cfg_(load(opt_.config_path)), lock_(opt_.runtime_dir),
      seg_(opt_.runtime_dir), graph_(seg_), status_pub_(seg_) {
    devices_ = make_devices(cfg_); // validates every device before anything starts
    calib_.set_screen(cfg_.screen);
    // The graph, in topological order. Every node reads raw gaze; each runs
    // only while one of its outputs is needed.
    graph_.add(std::make_unique<FilterNode>(cfg_));
    graph_.add(std::make_unique<Gaze3DNode>(cfg_, seg_));
    graph_.add(std::make_unique<EventsNode>(cfg_));
    graph_.add(std::make_unique<PredictNode>(cfg_));
    if (cfg_.udp.enabled) udp_ = std::make_unique<UdpPublisher>(cfg_.udp, seg_, graph_);

    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    signal_fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
    loop_.add(signal_fd_, EPOLLIN, [this](uint32_t) { on_signal(); });
    control_ = std::make_unique<ControlServer>(
        loop_, opt_.runtime_dir + "/" FOVEA_CONTROL_SOCKET,
        [this](const nlohmann::json& r, ControlSession& s) { return handle(r, s); },
        [this](ControlSession& s) {
            for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i)
                if (s.subscribed & (1u << i)) graph_.set_demand(fovea_stream_id(i), -1);
            s.subscribed = 0;
            calib_.drop_session(s.fd);
        });
}

Daemon::~Daemon() {
    control_.reset();
    if (udp_) udp_->stop();
    stop_devices();
    udp_.reset();
    loop_.remove(signal_fd_);
    close(signal_fd_);
}

std::vector<std::unique_ptr<DeviceRunner>> Daemon::make_devices(DaemonConfig& cfg) {
    std::vector<std::unique_ptr<DeviceRunner>> out;
    for (BuiltDevice& d : build_devices(cfg)) {
        Capabilities caps = d.adaptor->capabilities();
        if ((caps.flags & FOVEA_CAP_GAZE) && caps.nominal_rate_hz > 0) cfg.eye_rate_hz = caps.nominal_rate_hz;
        const bool eye = !(caps.flags & FOVEA_CAP_HEAD_POSE);
        out.push_back(std::make_unique<DeviceRunner>(d.entry->name, d.entry->driver, d.id, std::move(d.adaptor),
                                                     seg_, graph_, status_pub_, eye ? &calib_map_ : nullptr));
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
    seg_.mark_running(); // the control socket already listens (constructor)
    log_info("running: runtime {} shm {} control {}{}", opt_.runtime_dir, seg_.name(), control_->path(),
             udp_ ? fmt::format(" udp {}:{}", cfg_.udp.bind, udp_->port()) : std::string());
    sd_notify_ready();
    while (running_) {
        loop_.run_once(100);
        tick();
    }
    log_info("stopping");
    return 0;
}

void Daemon::tick() {
    int64_t now = mono_ns();
    seg_.heartbeat(now);
    if (now - last_tick_ >= 1'000'000'000) {
        last_tick_ = now;
        for (auto& d : devices_) d->tick(now);
    }
}

void Daemon::on_signal() {
    signalfd_siginfo si;
    while (read(signal_fd_, &si, sizeof si) == ssize_t(sizeof si)) {
        if (si.ssi_signo == SIGHUP) {
            std::string err = reload();
            if (err.empty()) log_info("configuration reloaded from {}", cfg_.source);
            else log_error("reload failed, keeping the running configuration: {}", err);
        } else {
            running_ = false;
        }
    }
}

std::string Daemon::reload() {
    DaemonConfig next;
    try {
        next = load(opt_.config_path);
    } catch (const std::exception& e) {
        return e.what();
    }
    // Build the new devices first: a bad device table must not stop the old ones.
    DaemonConfig prev = std::move(cfg_);
    cfg_ = std::move(next);
    std::vector<std::unique_ptr<DeviceRunner>> fresh;
    try {
        fresh = make_devices(cfg_);
    } catch (const std::exception& e) {
        cfg_ = std::move(prev);
        return e.what();
    }
    bool udp_changed = cfg_.udp.enabled != prev.udp.enabled || cfg_.udp.bind != prev.udp.bind ||
                       cfg_.udp.port != prev.udp.port || cfg_.udp.max_subscribers != prev.udp.max_subscribers;
    std::unique_ptr<UdpPublisher> fresh_udp;
    if (udp_changed && cfg_.udp.enabled) {
        if (udp_) udp_->stop(); // frees the port; its subscribers must resubscribe
        try {
            fresh_udp = std::make_unique<UdpPublisher>(cfg_.udp, seg_, graph_);
        } catch (const std::exception& e) {
            if (udp_) udp_->start();
            cfg_ = std::move(prev);
            return e.what();
        }
    }
    stop_devices();
    graph_.configure(cfg_);
    calib_.set_screen(cfg_.screen);
    devices_ = std::move(fresh);
    if (udp_changed) {
        udp_.reset();
        udp_ = std::move(fresh_udp);
        if (udp_) udp_->start();
    }
    start_devices();
    return "";
}

nlohmann::json Daemon::handle(const nlohmann::json& req, ControlSession& s) {
    const std::string cmd = req["cmd"];
    if (cmd == "ping") return {{"ok", true}};
    if (cmd == "status") return status_json();
    if (cmd == "devices") return {{"ok", true}, {"devices", devices_json()}};
    if (cmd == "streams") return {{"ok", true}, {"streams", streams_json()}};
    if (cmd == "subscribe") return change_subscription(req, s, true);
    if (cmd == "unsubscribe") return change_subscription(req, s, false);
    if (cmd == "calibrate" || cmd == "validate") return calib_.handle(s.fd, req);
    if (cmd == "device") return device_command(req);
    if (cmd == "reload") {
        std::string err = reload();
        return err.empty() ? nlohmann::json{{"ok", true}} : error("reload failed: " + err);
    }
    return error(fmt::format("unknown cmd \"{}\" (known: ping, status, devices, streams, subscribe, "
                             "unsubscribe, calibrate, validate, device, reload)", cmd));
}

// {"cmd":"device","name":N,"send":"ET_CAL 9"} queues a line for a device with
// its own command channel (SMI: its calibration and validation dialogue);
// {"cmd":"device","name":N,"receive":true} returns the messages it sent back.
nlohmann::json Daemon::device_command(const nlohmann::json& req) {
    const std::string name = req.value("name", "");
    DeviceRunner* dev = nullptr;
    for (auto& d : devices_)
        if (d->name() == name) dev = d.get();
    if (!dev) return error(fmt::format("no device named \"{}\"", name));
    ControlPassthrough* p = dev->passthrough();
    if (!p) return error(fmt::format("device \"{}\" has no command channel", name));
    if (req.contains("send")) {
        if (!req["send"].is_string()) return error("\"send\" must be a string");
        std::string line = req["send"];
        if (line.empty() || line.size() > 1024 || line.find_first_of("\r\n") != std::string::npos)
            return error("\"send\" must be one line of 1 to 1024 characters");
        p->send_command(line);
        return {{"ok", true}};
    }
    nlohmann::json msgs = nlohmann::json::array();
    std::string m;
    while (msgs.size() < 256 && p->poll_message(m)) msgs.push_back(m);
    return {{"ok", true}, {"messages", msgs}};
}

nlohmann::json Daemon::change_subscription(const nlohmann::json& req, ControlSession& s, bool on) {
    if (!req.contains("streams") || !req["streams"].is_array() || req["streams"].empty())
        return error("\"streams\" must be a non-empty array of stream names or ids");
    uint32_t bits = 0;
    for (const auto& v : req["streams"]) {
        if (v.is_string()) {
            const StreamSpec* sp = stream_by_name(v.get<std::string>());
            if (!sp) return error(fmt::format("unknown stream \"{}\"", v.get<std::string>()));
            bits |= 1u << sp->id;
        } else if (v.is_number_unsigned() && v.get<uint64_t>() < FOVEA_STREAM_COUNT) {
            bits |= 1u << v.get<uint32_t>();
        } else {
            return error(fmt::format("bad stream {}", v.dump()));
        }
    }
    for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i) {
        uint32_t b = 1u << i;
        if (!(bits & b)) continue;
        if (on && !(s.subscribed & b)) {
            s.subscribed |= b;
            graph_.set_demand(fovea_stream_id(i), +1);
        } else if (!on && (s.subscribed & b)) {
            s.subscribed &= ~b;
            graph_.set_demand(fovea_stream_id(i), -1);
        }
    }
    nlohmann::json names = nlohmann::json::array();
    for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i)
        if (s.subscribed & (1u << i)) names.push_back(stream_specs()[i].name);
    return {{"ok", true}, {"subscribed", names}};
}

nlohmann::json Daemon::streams_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& sp : stream_specs()) {
        const fovea_stream_desc& d = seg_.stream(sp.id);
        out.push_back({{"id", sp.id},
                       {"name", sp.name},
                       {"record_type", d.record_type},
                       {"record_size", d.record_size},
                       {"slot_count", d.slot_count},
                       {"published", __atomic_load_n(&d.write_seq, __ATOMIC_ACQUIRE)},
                       {"demand", graph_.demand(sp.id)},
                       {"active", (__atomic_load_n(&d.flags, __ATOMIC_ACQUIRE) & FOVEA_STREAM_ACTIVE) != 0}});
    }
    return out;
}

nlohmann::json Daemon::devices_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& d : devices_) out.push_back(d->describe());
    return out;
}

nlohmann::json Daemon::status_json() const {
    const fovea_shm_header& h = seg_.header();
    return {{"ok", true},
            {"daemon",
             {{"version", FOVEA_VERSION},
              {"protocol", FOVEA_PROTOCOL_VERSION},
              {"pid", getpid()},
              {"generation", h.generation},
              {"uptime_s", double(mono_ns() - h.start_ns) * 1e-9},
              {"runtime_dir", opt_.runtime_dir},
              {"config", cfg_.source},
              {"shm", seg_.name()}}},
            {"devices", devices_json()},
            {"streams", streams_json()},
            {"stages", graph_.describe()},
            {"udp", udp_ ? udp_->describe() : nlohmann::json{{"enabled", false}}}};
}

} // namespace fovea

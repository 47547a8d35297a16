// fovead as an object: owns the segment, the stage graph, the devices, the
// publishers and the control socket, and runs the main loop.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration.h"
#include "config.h"
#include "control_server.h"
#include "device_runner.h"
#include "event_loop.h"
#include "graph/stage_graph.h"
#include "runtime_dir.h"
#include "segment.h"
#include "systemd_notify.h"
#include "udp_publisher.h"

namespace fovea {

struct DaemonOptions {
    std::string config_path;  // empty = built-in defaults
    std::string runtime_dir;  // resolved and absolute
};

class Daemon {
public:
    // Builds everything and validates the whole configuration before any
    // device starts. Throws ConfigError (exit 2) or std::runtime_error.
    explicit Daemon(DaemonOptions opt);
    ~Daemon();
    int run(); // until SIGTERM/SIGINT; returns the exit status

private:
    static DaemonConfig load(const std::string& path);
    // Builds the runners and records the eye device's nominal rate in cfg.
    std::vector<std::unique_ptr<DeviceRunner>> make_devices(DaemonConfig& cfg);
    void start_devices();
    void stop_devices();
    std::string reload(); // "" on success, else the error
    void on_signal();
    void tick();
    nlohmann::json handle(const nlohmann::json& req, ControlSession& s);
    nlohmann::json device_command(const nlohmann::json& req);
    nlohmann::json change_subscription(const nlohmann::json& req, ControlSession& s, bool on);
    nlohmann::json status_json() const;
    nlohmann::json streams_json() const;
    nlohmann::json devices_json() const;

    DaemonOptions opt_;
    DaemonConfig cfg_;
    InstanceLock lock_;
    Segment seg_;
    StageGraph graph_;
    StatusPublisher status_pub_;
    CalibrationMap calib_map_;
    CalibrationService calib_{seg_, calib_map_};
    std::vector<std::unique_ptr<DeviceRunner>> devices_;
    std::unique_ptr<UdpPublisher> udp_;
    EventLoop loop_;
    std::unique_ptr<ControlServer> control_;
    int signal_fd_ = -1;
    SystemdNotifier notify_; // readiness and the watchdog (no-op outside systemd)
    bool running_ = true;
    int64_t last_tick_ = 0;
};

} // namespace fovea

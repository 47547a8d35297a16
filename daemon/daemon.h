// fovead as an object: owns the segment, the stage graph, the devices, the
// publishers, the control and command sockets, and runs the main loop.
#pragma once

#include <signal.h>

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "access.h"
#include "calibration_service.h"
#include "command_router.h"
#include "command_server.h"
#include "config.h"
#include "control_server.h"
#include "cpu_latency.h"
#include "device_runner.h"
#include "device_set.h"
#include "event_loop.h"
#include "graph/stage_graph.h"
#include "runtime_dir.h"
#include "seat/seat_service.h"
#include "segment.h"
#include "systemd_notify.h"
#include "udp_publisher.h"

namespace fovea {

struct DaemonOptions {
    std::string config_path;  // empty = built-in defaults
    std::string runtime_dir;  // resolved and absolute
};

// The signals the daemon's main loop reads from its signalfd (TERM, INT,
// HUP). block_daemon_signals() blocks them in the calling thread: call it
// before any thread starts, so that every thread inherits the mask.
sigset_t daemon_signals();
void block_daemon_signals();

class Daemon {
public:
    // Builds everything and validates the whole configuration before any
    // device starts. Throws ConfigError (exit 2) or std::runtime_error.
    explicit Daemon(DaemonOptions opt);
    ~Daemon();
    int run(); // until SIGTERM/SIGINT; returns the exit status

    // The graph of a plan: per eye source the nodes of its configured
    // derived streams; sealed. Used by the daemon and its tests.
    static std::unique_ptr<StageGraph> make_graph(const DaemonConfig& cfg, const DevicePlan& plan, Segment& seg);

private:
    static DaemonConfig load(const std::string& path);
    // The segment and everything that refers to its stream ids.
    void make_streams(DevicePlan& plan);
    std::vector<std::unique_ptr<DeviceRunner>> make_runners(DevicePlan& plan);
    void start_devices();
    void stop_devices();
    std::string reload(); // "" on success, else the error
    void on_signal();
    void tick();
    void keep_alive(); // the heartbeat and the systemd watchdog ping, also while a reload waits for seats
    nlohmann::json handle(const nlohmann::json& req, ControlSession& s);
    nlohmann::json change_subscription(const nlohmann::json& req, ControlSession& s, bool on);
    void drop_subscriptions(ControlSession& s);
    nlohmann::json status_json() const;
    nlohmann::json streams_json() const;
    nlohmann::json devices_json() const;

    DaemonOptions opt_;
    DaemonConfig cfg_;
    InstanceLock lock_;
    Access access_;
    std::string primary_eye_, primary_head_;
    std::unique_ptr<Segment> seg_;
    std::unique_ptr<StageGraph> graph_;
    std::unique_ptr<StatusPublisher> status_pub_;
    CalibrationMap calib_map_;
    std::unique_ptr<CalibrationService> calib_;
    std::vector<std::unique_ptr<DeviceRunner>> devices_;
    CommandRouter router_{devices_, access_};
    std::unique_ptr<UdpPublisher> udp_;
    EventLoop loop_;
    uint64_t next_session_ = 0;
    std::unique_ptr<ControlServer> control_;
    std::unique_ptr<CommandServer> command_;
    std::unique_ptr<SeatService> seats_; // leases and watchdogs of the seats
    int signal_fd_ = -1;
    SystemdNotifier notify_; // readiness and the watchdog (no-op outside systemd)
    CpuLatencyRequest cpu_latency_; // [daemon] cpu_wake_latency_us, held while the daemon runs
    bool running_ = true;
    int64_t last_tick_ = 0;
};

} // namespace fovea

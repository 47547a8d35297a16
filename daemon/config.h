// fovead's configuration: TOML via toml++. Loading either yields a complete,
// validated configuration or throws ConfigError naming file, line and key;
// nothing starts half-configured.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "config_error.h"
#include "fovea_protocol.h"
#include "foundation/geometry.h"
#include "stages/one_euro.h"

namespace fovea {

struct UdpConfig {
    bool enabled = true;
    std::string bind = "127.0.0.1"; // loopback unless configured otherwise
    uint16_t port = FOVEA_UDP_DEFAULT_PORT; // 0 = any free port (see status)
    uint32_t max_subscribers = 64;
    // Entries one source address may hold: one program (or one host, or every
    // local user, who all share 127.0.0.1) cannot take the whole table.
    uint32_t max_per_host = 16;
};

// Shared memory (docs/protocol.md §4.5): how often a notify word is woken
// for readers that do not announce their sleeps (1.0 clients) until one is
// found; 0 = on every publish.
struct ShmConfig {
    int64_t unannounced_wake_us = 100'000;
};

// [daemon]: the fovead process itself.
struct DaemonTable {
    // A PM QoS CPU wake-latency request held while fovead runs (cpu_latency.h);
    // absent = none.
    std::optional<int32_t> cpu_wake_latency_us;
    static constexpr int32_t kMaxCpuWakeLatencyUs = 1'000'000; // deeper than any idle state's exit latency
    // A generic actuator's controller that sends nothing for this long loses
    // control to the next operator (0 = never); seats have their watchdog.
    double controller_idle_s = 30;
};

// gaze.filtered (docs/accuracy.md chooses the defaults from the jitter-lag curve).
struct FilterConfig {
    std::string kind = "one_euro"; // one_euro | moving_average | kalman | stampe | none
    double mincutoff_hz = 0.5;
    double beta_per_deg = 0.5;     // cutoff gains beta Hz per deg/s of gaze speed
    double dcutoff_hz = 1.0;
    int moving_average_n = 8;
    double kalman_q = 1000, kalman_r = 0.04;
};

// gaze.3d: binocular vergence and the world point through the head pose.
struct VergenceConfig {
    std::string method = "filtered"; // filtered | ray_midpoint | screen_disparity
    double ipd_m = 0.063;
    double tracker_offset_m[3] = {0, 0, 0};  // tracker frame -> head frame
    // Where the head tracker's transmitter sits: "room" (head poses are world
    // poses) or "seat" (they are relative to the primary seat, whose attitude
    // the world transform composes; docs/seat.md "Gaze on a moving seat").
    std::string transmitter = "room";
    double seat_pivot_m[3] = {0, 0, 0}; // the seat's rotation centre in the transmitter's frame
    double eyes_in_sensor_m[3] = {0, 0, 0};  // head frame in the head sensor's frame
};

// events and metrics.
struct EventsConfig {
    std::string eye = "average"; // average | left | right
    std::string stimulus = "still"; // still | moving: EventDetectorParams{} or ::moving_stimuli()
    double delay_ms = 100;       // decision look-ahead
    double metrics_window_s = 10;
    double metrics_update_hz = 2;
};

// Who may do what on the control and command sockets (docs/configuration.md).
struct AccessConfig {
    bool configured = false; // an [access] table was given
    std::vector<std::string> reader_groups{"fovea"};
    std::vector<std::string> operator_groups{"fovea-operator"};
};

struct DeviceEntry {
    std::string name;
    std::string driver;
    const toml::table* table = nullptr; // owned by DaemonConfig::root; daemon keys removed
    // Daemon keys of a [[device]] table (the driver never sees them):
    std::optional<bool> primary;        // primary = true/false: overrides the first-of-its-role rule
    std::vector<std::string> derived;   // derived streams of a non-primary eye source
    std::shared_ptr<toml::table> seat;  // [device.seat]: a seat's envelope, washout and lease (docs/seat.md)
    toml::source_region primary_at, derived_at; // for error messages
};

struct DaemonConfig {
    std::string source = "<built-in defaults>";
    std::string text; // the TOML as read (for recordings: the `session` control query)
    DaemonTable daemon;
    Screen screen;
    UdpConfig udp;
    ShmConfig shm;
    FilterConfig filter;
    VergenceConfig vergence;
    EventsConfig events;
    AccessConfig access;
    std::vector<DeviceEntry> devices;
    double eye_rate_hz = 250; // set from the eye device's nominal rate once devices are built
    std::shared_ptr<toml::table> root; // keeps device tables alive
};

// Parses and validates path. Throws ConfigError.
DaemonConfig load_config(const std::string& path);
// 1 to 31 ASCII letters, digits, '_', '-' or '.' (docs/configuration.md).
bool valid_device_name(std::string_view name);
// Parses TOML text (source names it in errors). Throws ConfigError.
DaemonConfig parse_config(std::string_view text, const std::string& source);
// Validates an already parsed document (it becomes DaemonConfig::root and
// gains the default device when it has none). Throws ConfigError.
DaemonConfig parse_config_table(std::shared_ptr<toml::table> root, const std::string& source);

} // namespace fovea

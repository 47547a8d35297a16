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
#include "screen.h"
#include "stages/one_euro.h"

namespace fovea {

struct UdpConfig {
    bool enabled = true;
    std::string bind = "127.0.0.1"; // loopback unless configured otherwise
    uint16_t port = FOVEA_UDP_DEFAULT_PORT; // 0 = any free port (see status)
    uint32_t max_subscribers = 64;
};

struct FilterConfig {
    double mincutoff_hz = 0.5;
    double beta_per_deg = 0.4; // cutoff gains beta Hz per deg/s of gaze speed
    double dcutoff_hz = 1.0;
};

struct DeviceEntry {
    std::string name;
    std::string driver;
    const toml::table* table = nullptr; // owned by DaemonConfig::root
};

struct DaemonConfig {
    std::string source = "<built-in defaults>";
    Screen screen;
    UdpConfig udp;
    FilterConfig filter;
    std::vector<DeviceEntry> devices;
    std::shared_ptr<toml::table> root; // keeps device tables alive
};

// Parses and validates path. Throws ConfigError.
DaemonConfig load_config(const std::string& path);
// Parses TOML text (source names it in errors). Throws ConfigError.
DaemonConfig parse_config(std::string_view text, const std::string& source);

} // namespace fovea

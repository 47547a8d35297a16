// The adaptor interface: one driver per device kind, in the spirit of gpsd's
// driver table and Monado's xrt_device. An adaptor owns its transport, runs on
// its own thread, stamps each sample with CLOCK_MONOTONIC at read time and hands
// it to a SampleSink. Adding a device = one folder under adaptors/ plus one line
// in adaptors/registry.cpp.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>
#include <toml++/toml.h>

#include "byte_stream.h"
#include "fovea_protocol.h"
#include "foundation/geometry.h"

namespace fovea {

// What a device claims to deliver (FOVEA_CAP_* flags and rates).
struct Capabilities {
    uint32_t flags = 0;
    double nominal_rate_hz = 0;
    int64_t lag_ns = 0;  // constant device lag (e.g. the Flock's filter delay)
    std::string model;   // human-readable model name
};

// Receives an adaptor's output. Called on the adaptor's thread; never blocks
// and never allocates. The adaptor fills header times; the sink assigns seq.
class SampleSink {
public:
    virtual ~SampleSink() = default;
    virtual void gaze(fovea_gaze_sample& s) = 0;
    virtual void head_pose(fovea_head_pose& p) = 0;
    virtual void status(fovea_device_state state, uint32_t error_code,
                        std::string_view message) = 0;
};

// A device failed (could not open, disappeared, spoke garbage past recovery).
// The daemon marks it lost and retries with backoff.
class DeviceError : public std::runtime_error {
public:
    explicit DeviceError(const std::string& what, uint32_t code = 0)
        : std::runtime_error(what), code_(code) {}
    uint32_t code() const { return code_; }

private:
    uint32_t code_;
};

class Adaptor {
public:
    virtual ~Adaptor() = default;
    virtual Capabilities capabilities() const = 0;
    // Connect and run the device's init sequence. Throws DeviceError.
    virtual void open() = 0;
    // Stream until stop becomes true (return) or the device is lost (throw
    // DeviceError). Must notice stop within 100 ms.
    virtual void run(SampleSink& sink, const std::atomic<bool>& stop) = 0;
    virtual void close() noexcept = 0;
};

// Everything a driver's factory gets from the daemon's configuration.
struct DeviceConfig {
    std::string name;        // [[device]] name, unique
    std::string driver;      // registry name
    uint16_t device_id = 0;  // daemon-assigned
    const toml::table* table = nullptr; // the [[device]] table itself
    std::string source;      // config file path, for error messages
    Screen screen;
    // Wraps a serial adaptor's stream after it opens (fovea-sim regress
    // re-stamps replayed bytes with their logged times); empty in fovead.
    std::function<std::unique_ptr<ByteStream>(std::unique_ptr<ByteStream>)> wrap_stream;
};

struct Driver {
    std::string_view name;
    std::string_view description;
    // Validates the options (throws ConfigError) and builds the adaptor.
    std::unique_ptr<Adaptor> (*create)(const DeviceConfig& cfg);
};

std::span<const Driver> drivers();
const Driver* find_driver(std::string_view name);

} // namespace fovea

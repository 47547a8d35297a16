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
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <toml++/toml.h>

#include "byte_stream.h"
#include "fovea_command.h"
#include "fovea_protocol.h"
#include "foundation/geometry.h"

namespace fovea {

// What a device is for. The adaptor declares its roles; the daemon reads
// them here and nowhere else (eye sources feed the gaze streams and the
// graph, head sources the head streams, actuators take commands).
enum DeviceRole : uint32_t {
    kRoleEye = 0x1,
    kRoleHead = 0x2,
    kRoleActuator = 0x4,
};
struct RoleSet {
    uint32_t bits = 0;
    bool has(DeviceRole r) const { return (bits & r) != 0; }
};
inline std::string role_names(RoleSet r) { // "eye", "head+actuator", "none"
    std::string out;
    for (auto [bit, n] : {std::pair{kRoleEye, "eye"}, {kRoleHead, "head"}, {kRoleActuator, "actuator"}})
        if (r.has(bit)) out += (out.empty() ? "" : "+") + std::string(n);
    return out.empty() ? "none" : out;
}

// One stream a device publishes besides its role's classic stream (gaze for
// an eye, head pose for a head): the daemon names it "KIND@DEVICE" and
// SampleSink::publish(index, record) writes to it.
struct OutputDecl {
    std::string kind;      // [a-z0-9_.]+, e.g. "actuator.state"
    uint32_t record_type;  // fovea_record_type or a later type
    uint32_t record_size;  // bytes, a multiple of 8
    uint32_t slot_count = 1024; // ring size, a power of two
};

// One axis of an actuator: the daemon clamps targets into [min, max]; the
// device itself limits the rate.
struct AxisSpec {
    std::string name;    // "pitch"
    std::string unit;    // "deg", "m"
    double min = 0, max = 0;
    double max_rate = 0; // unit per second, 0 = unlimited
    double neutral = 0;
};

// What a device claims to deliver (FOVEA_CAP_* flags and rates). roles and
// outputs fix the daemon's stream table at start: they must not change after
// open(); rates, flags and model may.
struct Capabilities {
    uint32_t flags = 0;
    RoleSet roles;
    double nominal_rate_hz = 0;
    int64_t lag_ns = 0;  // constant device lag (e.g. the Flock's filter delay)
    std::string model;   // human-readable model name
    std::vector<OutputDecl> outputs;
    std::vector<AxisSpec> axes; // actuators
    bool text_commands = false; // takes device command lines (SMI's calibration dialogue)
};

// A command for the device, already checked by the daemon against what the
// device declared (axis count, limits). Fixed size: passes through a
// lock-free queue.
struct DeviceCommand {
    enum Op : uint32_t { SetTarget = FOVEA_CMD_SET_TARGET, Stop = FOVEA_CMD_STOP, Neutral = FOVEA_CMD_NEUTRAL,
                         Release = FOVEA_CMD_RELEASE, Text = 100 };
    Op op = Stop;
    uint32_t axis_count = 0;
    uint64_t seq = 0; // the daemon's command number, reported back in state records
    double target[FOVEA_CMD_MAX_AXES] = {};
    char text[1028] = {}; // Text: one line, NUL-terminated
};

// Receives an adaptor's output and hands it its commands. Called on the
// adaptor's thread; never blocks and never allocates. The adaptor fills
// device_id, flags and the times; the segment stamps type, size and seq.
class SampleSink {
public:
    virtual ~SampleSink() = default;
    virtual void gaze(fovea_gaze_sample& s) = 0;
    virtual void head_pose(fovea_head_pose& p) = 0;
    virtual void status(fovea_device_state state, uint32_t error_code,
                        std::string_view message) = 0;
    // A record for the device's declared output `output` (index into
    // Capabilities::outputs).
    virtual void publish(uint32_t output, void* record) { (void)output, (void)record; }
    // The next command for the device, if any.
    virtual bool next_command(DeviceCommand& c) { (void)c; return false; }
    // A message from the device for the control API (SMI: ET_CAL, ET_PNT, ...).
    virtual void device_message(std::string_view line) { (void)line; }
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

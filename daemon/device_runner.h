// One device: its adaptor on its own thread, with open/run/retry-with-backoff,
// state reporting on the status stream, and the entry of its samples into the
// shared-memory streams and the stage graph.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "adaptor.h"
#include "adaptor_util.h"
#include "histogram.h"

namespace fovea {

class CalibrationMap;
class Segment;
class StageGraph;

// The device-status stream has one writer per device: serialise them. State
// changes are rare, so a mutex here is off the per-sample path.
class StatusPublisher {
public:
    explicit StatusPublisher(Segment& seg) : seg_(seg) {}
    void publish(fovea_device_status& st);

private:
    Segment& seg_;
    std::mutex mu_;
};

class DeviceRunner final : private SampleSink {
public:
    // calib: Fovea's calibration map for an eye device (nullptr: none).
    DeviceRunner(std::string name, std::string driver, uint16_t id, std::unique_ptr<Adaptor> a,
                 Segment& seg, StageGraph& graph, StatusPublisher& status, const CalibrationMap* calib);
    ~DeviceRunner() override;

    void start();
    void stop(); // joins; idempotent
    void tick(int64_t now_ns); // main thread, ~1 Hz: measured rate
    nlohmann::json describe() const;
    const Capabilities& capabilities() const { return caps_; } // before start() only
    // The device's own command channel (SMI calibration), or nullptr.
    ControlPassthrough* passthrough() { return dynamic_cast<ControlPassthrough*>(adaptor_.get()); }
    const std::string& name() const { return name_; }

private:
    void loop(); // the shared device loop (adaptors/common/device_loop.h)
    void gaze(fovea_gaze_sample& s) override;
    void head_pose(fovea_head_pose& p) override;
    void status(fovea_device_state state, uint32_t code, std::string_view msg) override;

    std::string name_, driver_;
    uint16_t id_;
    std::unique_ptr<Adaptor> adaptor_;
    Capabilities caps_;
    Segment& seg_;
    StageGraph& graph_;
    StatusPublisher& status_pub_;
    const CalibrationMap* calib_;
    std::thread thread_;
    std::atomic<bool> stop_{false};

    Histogram pipeline_ns_; // read stamp -> published and through the stage graph

    std::atomic<uint64_t> samples_{0};
    std::atomic<uint32_t> state_{FOVEA_DEV_ABSENT};
    std::atomic<uint32_t> error_code_{0};
    std::atomic<uint64_t> losses_{0};
    mutable std::mutex info_mu_; // message and rate: written rarely, read by control
    std::string message_;
    double measured_hz_ = 0;
    uint64_t last_samples_ = 0;
    int64_t last_tick_ = 0;
};

} // namespace fovea

// One device: its adaptor on its own thread, with open/run/retry-with-backoff,
// state reporting on the status stream, and the entry of its samples into the
// shared-memory streams and the stage graph.
#pragma once

#include <array>
#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "adaptor.h"
#include "adaptor_util.h"
#include "device_set.h"
#include "histogram.h"
#include "spsc_queue.h"

namespace fovea {

class CalibrationMap;
class SeatTicker;
struct SeatLink;
class Segment;
class StageGraph;

// The device-status stream has one writer per device: serialise them. State
// changes are rare, so a mutex here is off the per-sample path.
class StatusPublisher {
public:
    explicit StatusPublisher(Segment& seg) : seg_(seg) {}
    void publish(fovea_device_status& st); // device_id and times set by the caller

private:
    Segment& seg_;
    std::mutex mu_;
};

class DeviceRunner final : private SampleSink {
public:
    // calib: Fovea's calibration map for the primary eye device (nullptr: none).
    DeviceRunner(BuiltDevice d, Segment& seg, StageGraph& graph, StatusPublisher& status,
                 const CalibrationMap* calib);
    ~DeviceRunner() override;

    void start();
    void stop(); // joins; idempotent
    void tick(int64_t now_ns); // main thread, ~1 Hz: measured rate
    nlohmann::json describe() const;
    const Capabilities& capabilities() const { return caps_; } // before start() only
    const std::string& name() const { return name_; }
    uint16_t id() const { return id_; }
    const DeviceRoute& route() const { return route_; }
    // What the daemon checks commands against: fixed when the device was built.
    const Capabilities& declared() const { return declared_; }
    bool streaming() const { return state_.load() == FOVEA_DEV_STREAMING; }

    // Commands (main thread): queued for the adaptor's thread; false when the
    // queue is full. Device messages (SMI's calibration dialogue) come back
    // through take_messages(); the oldest are dropped past kMaxMessages and
    // counted in messages_dropped().
    static constexpr size_t kMaxMessages = 256;
    bool submit(const DeviceCommand& c);
    std::vector<std::string> take_messages(size_t max);
    uint64_t messages_dropped() const { return messages_dropped_.load(); }
    uint64_t next_command_seq() { return ++command_seq_; }
    // A seat (seat/seat_config.h is_seat): its envelope, lease flags and
    // intent queue; nullptr for every other device.
    SeatLink* seat() const { return seat_.get(); }
    void unuse_command_seq() { --command_seq_; } // the command was not queued

private:
    void loop(); // the shared device loop (adaptors/common/device_loop.h)
    void gaze(fovea_gaze_sample& s) override;
    void head_pose(fovea_head_pose& p) override;
    void status(fovea_device_state state, uint32_t code, std::string_view msg) override;
    void publish(uint32_t output, void* record) override;
    bool next_command(DeviceCommand& c) override;
    void device_message(std::string_view line) override;
    void mark_streams(bool active);

    std::string name_, driver_;
    uint16_t id_;
    std::unique_ptr<Adaptor> adaptor_;
    Capabilities caps_;
    const Capabilities declared_;
    const DeviceRoute route_;
    Segment& seg_;
    StageGraph& graph_;
    StatusPublisher& status_pub_;
    const CalibrationMap* calib_;
    std::thread thread_;
    std::atomic<bool> stop_{false};

    Histogram pipeline_ns_; // read stamp -> published and through the stage graph
    Histogram visible_ns_;  // read stamp -> raw gaze record in the ring (before any wake)

    std::atomic<uint64_t> samples_{0};
    std::atomic<uint32_t> state_{FOVEA_DEV_ABSENT};
    std::atomic<uint32_t> error_code_{0};
    std::atomic<uint64_t> losses_{0};
    mutable std::mutex info_mu_; // message and rate: written rarely, read by control
    std::string message_;
    double measured_hz_ = 0;
    uint64_t last_samples_ = 0;
    int64_t last_tick_ = 0;

    SpscQueue<DeviceCommand, 16> commands_;
    // Seat (device thread, but seat_ is shared with the main thread).
    std::unique_ptr<SeatLink> seat_;
    std::unique_ptr<SeatTicker> ticker_; // the device-thread half (seat/seat_ticker.h)
    uint64_t command_seq_ = 0; // main thread
    mutable std::mutex msg_mu_; // device messages: rare, never on the sample path
    std::deque<std::string> messages_;
    std::atomic<uint64_t> messages_dropped_{0};
};

} // namespace fovea

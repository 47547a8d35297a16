// What fovead's device thread does, in miniature, for fovea-sim's regress,
// capture and probe commands and for tests: build an adaptor from a
// [[device]] table, open/run it with retry and backoff, and turn what it
// publishes into JSON lines (the .chk format, docs/devices.md).
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "adaptor.h"
#include "fovea_seat.h"

namespace fovea::sim {

// Builds an adaptor from an inline TOML table "{driver = "iscan", ...}";
// throws ConfigError / std::runtime_error.
std::unique_ptr<Adaptor> make_adaptor(const std::string& inline_table, const Screen& screen = {},
                                      toml::table* parsed = nullptr);
// wrap: DeviceConfig::wrap_stream (regress re-stamps replayed bytes).
std::unique_ptr<Adaptor> make_adaptor(const toml::table& t, const Screen& screen = {},
                                      std::function<std::unique_ptr<ByteStream>(std::unique_ptr<ByteStream>)> wrap = {});

// JSON line per record, without host times (deterministic under replay).
std::string gaze_json(const fovea_gaze_sample& s);
std::string pose_json(const fovea_head_pose& p);
// A seat.state record (fovea_seat.h); without host times, and without the
// rates (derived from host read times) unless asked.
std::string seat_json(const fovea_seat_state& s, bool rates = false);

// Collects records as JSON lines, and counts.
class JsonSink final : public SampleSink {
public:
    void gaze(fovea_gaze_sample& s) override;
    void head_pose(fovea_head_pose& p) override;
    void status(fovea_device_state st, uint32_t code, std::string_view msg) override;
    // Seat state records become lines; other outputs are counted.
    void publish(uint32_t output, void* record) override;
    void retry(int64_t delay_ns); // the device loop waits this long before the next open
    std::vector<std::string> lines() const;
    // Commands for the adaptor (as fovead's command path would queue them)
    // and the device messages it sent back.
    void push_command(const DeviceCommand& c);
    std::vector<std::string> take_messages();
    bool next_command(DeviceCommand& c) override;
    void device_message(std::string_view line) override;
    uint64_t gazes() const { return gazes_; }
    uint64_t poses() const { return poses_; }
    uint64_t published() const { return published_; }
    std::function<void(const fovea_gaze_sample&)> on_gaze;   // optional taps (tests, probe)
    std::function<void(const fovea_head_pose&)> on_pose;
    std::function<void(const fovea_seat_state&)> on_seat;
    bool record_lines = true;
    // Replaced by "DEVICE" in status messages (a replay's pty path or port).
    std::vector<std::string> redact;

private:
    mutable std::mutex m_;
    std::vector<std::string> lines_;
    std::deque<DeviceCommand> commands_;
    std::vector<std::string> messages_;
    std::atomic<uint64_t> gazes_{0}, poses_{0}, published_{0};
};

// fovead's device loop (adaptors/common/device_loop.h) until stop: status
// lines for opening, lost (code only: messages carry paths), error and
// stopped, and a retry line with each wait. Returns the number of
// DeviceErrors (losses and failed opens).
int run_with_retry(Adaptor& a, JsonSink& sink, const std::atomic<bool>& stop);

// A free UDP port on 127.0.0.1 (bound and released).
uint16_t free_udp_port();

} // namespace fovea::sim

// fovead's CPU wake-latency request ([daemon] cpu_wake_latency_us): held
// for the daemon's life, changed on reload, reported in status
// (foundation/cpu_latency_qos.h says what the kernel does with it;
// docs/service.md gives the numbers and the cost).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "foundation/cpu_latency_qos.h"

namespace fovea {

class CpuLatencyRequest {
public:
    // path: the PM QoS device (tests point it elsewhere). Holds nothing yet.
    explicit CpuLatencyRequest(std::string path = kCpuLatencyDevice);
    ~CpuLatencyRequest();
    CpuLatencyRequest(const CpuLatencyRequest&) = delete;
    CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;

    // Requests us microseconds (opening the device on first use), or drops
    // the request (nullopt). A failure is not fatal: it is logged as a
    // warning, kept for describe(), and any earlier request is dropped.
    void set(std::optional<int32_t> us);

    bool held() const { return fd_ >= 0; }
    const std::string& error() const { return error_; }
    // {"requested_us": N|null, "held": bool, "device": path, "error": "…" (only when not held)}
    nlohmann::json describe() const;

private:
    void drop();
    void fail(const std::string& what, int err);

    std::string path_;
    int fd_ = -1;
    std::optional<int32_t> requested_;
    std::string error_;
};

} // namespace fovea

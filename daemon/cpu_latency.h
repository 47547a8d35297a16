// A CPU wake-latency request held through the kernel's PM QoS interface
// (Documentation/power/pm_qos_interface.rst): while the file descriptor of
// /dev/cpu_dma_latency stays open with a value written to it, the cpuidle
// governor picks no idle state slower to leave than that many microseconds
// (0: the POLL state, so a wake needs no IPI; docs/service.md gives the
// numbers and the cost). Closing the descriptor drops the request, so a
// crashed daemon leaves nothing behind.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace fovea {

inline constexpr const char* kCpuLatencyDevice = "/dev/cpu_dma_latency";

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

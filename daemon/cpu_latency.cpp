#include "cpu_latency.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "log.h"

namespace fovea {

CpuLatencyRequest::CpuLatencyRequest(std::string path) : path_(std::move(path)) {}

CpuLatencyRequest::~CpuLatencyRequest() { drop(); }

void CpuLatencyRequest::drop() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
}

void CpuLatencyRequest::fail(const std::string& what, int err) {
    drop();
    error_ = fmt::format("{} {}: {}", what, path_, std::strerror(err));
    if (err == EACCES || err == EPERM)
        error_ += " (the service user needs write access: a udev rule, docs/service.md \"CPU wake latency\")";
    log_warn("cpu_wake_latency_us = {}: {}; running without the request", *requested_, error_);
}

void CpuLatencyRequest::set(std::optional<int32_t> us) {
    requested_ = us;
    error_.clear();
    if (!us) {
        if (fd_ >= 0) log_info("cpu wake latency request dropped");
        drop();
        return;
    }
    const bool opened = fd_ < 0;
    if (opened) {
        fd_ = open(path_.c_str(), O_WRONLY | O_CLOEXEC);
        if (fd_ < 0) return fail("cannot open", errno);
    }
    if (const int err = write_cpu_latency(fd_, *us)) return fail("cannot write the request to", err);
    log_info("cpu wake latency: {} {} µs through {}", opened ? "holding" : "now", *us, path_);
}

nlohmann::json CpuLatencyRequest::describe() const {
    nlohmann::json j{{"requested_us", requested_ ? nlohmann::json(*requested_) : nlohmann::json(nullptr)},
                     {"held", held()},
                     {"device", path_}};
    if (!error_.empty()) j["error"] = error_;
    return j;
}

} // namespace fovea

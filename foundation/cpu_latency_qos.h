// The kernel's PM QoS CPU latency request (Documentation/power/pm_qos_interface.rst):
// while a descriptor of /dev/cpu_dma_latency stays open with a value written
// to it, the cpuidle governor picks no idle state slower to leave than that
// many microseconds (0: the polling state, so a wake needs no IPI). Closing
// the descriptor drops the request, so a crashed holder leaves nothing behind.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

namespace fovea {

inline constexpr const char* kCpuLatencyDevice = "/dev/cpu_dma_latency";

// Writes us to fd, an open request: the kernel ABI is exactly 4 bytes, a
// native s32 (other lengths are parsed as hex text). 0 or an errno.
inline int write_cpu_latency(int fd, int32_t us) {
    const ssize_t n = write(fd, &us, sizeof us);
    return n == ssize_t(sizeof us) ? 0 : n < 0 ? errno : EIO;
}

// Opens path and requests us: the descriptor to keep open, or -errno.
inline int hold_cpu_latency(int32_t us, const char* path = kCpuLatencyDevice) {
    const int fd = open(path, O_WRONLY | O_CLOEXEC);
    if (fd < 0) return -errno;
    if (const int err = write_cpu_latency(fd, us)) {
        close(fd);
        return -err;
    }
    return fd;
}

// The request the CPUs honour now (the smallest any process holds; the
// kernel's default is 2000000000), or -errno where it cannot be read (root only on Debian).
inline int64_t read_cpu_latency(const char* path = kCpuLatencyDevice) {
    const int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return -errno;
    int32_t v = 0;
    const ssize_t n = read(fd, &v, sizeof v);
    const int err = errno;
    close(fd);
    return n == ssize_t(sizeof v) ? v : n < 0 ? -err : -EIO;
}

} // namespace fovea

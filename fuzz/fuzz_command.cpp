// Binary command packets (daemon/command_server.cpp, command_router.cpp) on
// the real SOCK_SEQPACKET socket of a running fovead with a synthetic
// actuator "arm" (one axis, -30..30 deg). The input is one packet; exactly
// one well-formed reply comes back, and an accepted or clamped target is
// finite and inside the axis' limits.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "daemon_harness.h"
#include "fovea_command.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto& d = fuzz::DaemonHarness::get();
    static int fd = d.connect_unix(FOVEA_COMMAND_SOCKET, SOCK_SEQPACKET);
    FUZZ_CHECK(fd >= 0);
    if (size > 4096) return 0; // an empty packet is refused like any short one
    FUZZ_CHECK(fuzz::send_retry(fd, data, size, 0) == ssize_t(size));
    fovea_command_reply r;
    ssize_t n = fuzz::recv_retry(fd, &r, sizeof r, 0);
    FUZZ_CHECK(n == ssize_t(sizeof r));
    FUZZ_CHECK(r.magic == FOVEA_CMD_MAGIC && r.size == sizeof r);
    FUZZ_CHECK(std::memchr(r.reason, 0, sizeof r.reason) != nullptr);
    FUZZ_CHECK(r.axis_count <= FOVEA_CMD_MAX_AXES);
    if (r.status == FOVEA_CMD_ACCEPTED || r.status == FOVEA_CMD_CLAMPED) {
        FUZZ_CHECK(r.error == FOVEA_CMD_OK);
        for (uint32_t i = 0; i < r.axis_count; ++i)
            FUZZ_CHECK(std::isfinite(r.applied[i]) && std::fabs(r.applied[i]) <= 30.0);
    } else {
        FUZZ_CHECK(r.status == FOVEA_CMD_REFUSED && r.error != FOVEA_CMD_OK && r.reason[0] != 0);
    }
    return 0;
}

// Fovea device logs (adaptors/common/device_log.*), what `fovea-sim replay`
// and `fovea decode` read: any file either reads to its end or stops with an
// error naming file:line.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "device_log.h"
#include "fuzz_check.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // A memfd, not a file in /tmp: rewriting a file on ext4 forces writeback
    // at close (auto_da_alloc), which held the fuzzer to 20 runs a second.
    static const int fd = memfd_create("fovea-fuzz-device-log", MFD_CLOEXEC);
    static const std::string path = "/proc/self/fd/" + std::to_string(fd);
    FUZZ_CHECK(fd >= 0 && ftruncate(fd, 0) == 0);
    FUZZ_CHECK(size == 0 || pwrite(fd, data, size, 0) == ssize_t(size));
    try {
        DeviceLogReader r(path);
        FUZZ_CHECK(!r.header().device.empty());
        (void)format_settings(r.header().settings);
        size_t bytes = 0;
        while (auto e = r.next()) {
            FUZZ_CHECK(e->dir == LogDir::ToHost || e->dir == LogDir::ToDevice || e->dir == LogDir::Event);
            bytes += e->bytes.size();
        }
        FUZZ_CHECK(bytes <= size);
    } catch (const std::runtime_error& e) {
        FUZZ_CHECK(std::string(e.what()).rfind(path, 0) == 0); // names the file
    }
    return 0;
}

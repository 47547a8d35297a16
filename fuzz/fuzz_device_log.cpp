// Fovea device logs (adaptors/common/device_log.*), what `fovea-sim replay`
// and `fovea decode` read: any file either reads to its end or stops with an
// error naming file:line.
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
    static const std::string path = "/tmp/fovea-fuzz-device-log-" + std::to_string(getpid()) + ".log";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    FUZZ_CHECK(f);
    FUZZ_CHECK(std::fwrite(data, 1, size, f) == size);
    std::fclose(f);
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

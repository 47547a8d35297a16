// CAN logs in candump's format (adaptors/seat/canopen/candump_log.*), what
// `fovea-sim regress` replays for a CANopen seat: any file either reads to
// its end or stops with an error naming file:line. What it reads is a
// candump log again: times from 0 and never backwards, identifiers of 11
// bits, at most 8 data bytes, and each frame written back as candump writes
// it parses to the same frame.
#include <sys/mman.h>
#include <unistd.h>

#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "canopen/candump_log.h"
#include "fuzz_check.h"

using namespace fovea;
using namespace fovea::seat_canopen;

namespace {
// A frame line as can-utils' candump -l writes it (lib.c sprint_canframe), so
// the check does not lean on the writer under test.
std::string candump_line(int64_t t_ns, const CanFrame& f, bool tx) {
    char data[17] = {};
    for (int i = 0; i < f.len; ++i) std::snprintf(data + 2 * i, 3, "%02X", f.data[i]);
    char line[96];
    std::snprintf(line, sizeof line, "(%010" PRId64 ".%06" PRId64 ") can0 %03X#%s %c", t_ns / 1'000'000'000,
                  t_ns % 1'000'000'000 / 1000, unsigned(f.id), data, tx ? 'T' : 'R');
    return line;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // A memfd, not a file in /tmp (fuzz_device_log.cpp says why).
    static const int fd = memfd_create("fovea-fuzz-candump", MFD_CLOEXEC);
    static const std::string path = "/proc/self/fd/" + std::to_string(fd);
    FUZZ_CHECK(fd >= 0 && ftruncate(fd, 0) == 0);
    FUZZ_CHECK(size == 0 || pwrite(fd, data, size, 0) == ssize_t(size));
    (void)looks_like_candump(path);
    try {
        const CandumpLog log = read_candump_log(path);
        int64_t last = 0;
        for (const CandumpEntry& e : log.entries) {
            FUZZ_CHECK(e.t_ns >= last);
            last = e.t_ns;
            if (e.kind == CandumpEntry::Kind::Event) continue;
            FUZZ_CHECK(e.frame.id <= 0x7FF && e.frame.len <= 8);
            CandumpEntry again;
            std::string why;
            FUZZ_CHECK(parse_candump_line(candump_line(e.t_ns, e.frame, e.tx), again, &why));
            FUZZ_CHECK(again.t_ns == e.t_ns && again.tx == e.tx && again.frame.id == e.frame.id &&
                       again.frame.len == e.frame.len && std::memcmp(again.frame.data, e.frame.data, 8) == 0);
        }
    } catch (const std::runtime_error& e) {
        FUZZ_CHECK(std::string(e.what()).rfind(path, 0) == 0); // names the file
    }
    return 0;
}

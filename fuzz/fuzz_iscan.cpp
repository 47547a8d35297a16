// ISCAN binary records (adaptors/iscan/codec.*), as the adaptor feeds them:
// byte 0 = word count - 1, byte 1 = the timing rule on/off, byte 2 = read
// size; the rest arrives from the serial port in reads of that size, 1 or
// 5 ms apart (the gap rule decides on them).
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_check.h"
#include "iscan/codec.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 3) return 0;
    const size_t words = 1 + data[0] % iscan::kMaxWords;
    const int64_t gap_ns = data[1] & 1 ? 2'000'000 : 0;
    const size_t chunk = 1 + data[2] % 64;
    std::span<const uint8_t> rest(data + 3, size - 3);
    iscan::Decoder d(words, gap_ns);
    uint64_t seen = 0;
    int64_t t = 1'000'000'000;
    for (size_t i = 0; i < rest.size(); i += chunk) {
        auto piece = rest.subspan(i, std::min(chunk, rest.size() - i));
        t += (i / chunk) % 3 == 0 ? 5'000'000 : 1'000'000;
        d.feed(piece, t, [&](const iscan::Record& r) {
            FUZZ_CHECK(r.n == words);
            FUZZ_CHECK(r.t_ns <= t);
            ++seen;
        });
    }
    const auto& st = d.stats();
    FUZZ_CHECK(st.records == seen);
    FUZZ_CHECK(seen * iscan::record_bytes(words) + st.garbage_bytes <= rest.size());
    return 0;
}

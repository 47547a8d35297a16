// Flock of Birds (adaptors/fob/codec.*): byte 0 picks the record format and
// the group/button bytes, byte 1 the highest FBB address, byte 2 the read
// size; the rest is what the serial port delivers. The same bytes also go
// through the host-command parser (the emulator's side).
#include <cstddef>
#include <cstdint>
#include <span>

#include "fob/codec.h"
#include "fuzz_check.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 3) return 0;
    static constexpr fob::Format kFormats[] = {fob::Format::Position,  fob::Format::Angles,    fob::Format::Matrix,
                                               fob::Format::PosAngles, fob::Format::PosMatrix, fob::Format::Quaternion,
                                               fob::Format::PosQuat};
    fob::Layout l;
    l.format = kFormats[data[0] % 7];
    l.group = data[0] & 0x10;
    l.button = data[0] & 0x20;
    const int max_addr = 1 + data[1] % 30;
    const size_t chunk = 1 + data[2] % 64;
    std::span<const uint8_t> rest(data + 3, size - 3);
    fob::Decoder d(l, max_addr);
    fob::CommandParser p(1 + (data[0] >> 6));
    uint64_t seen = 0;
    for (size_t i = 0; i < rest.size(); i += chunk) {
        auto piece = rest.subspan(i, std::min(chunk, rest.size() - i));
        d.feed(piece, int64_t(i), [&](const fob::Record& r) {
            FUZZ_CHECK(r.n == fob::words_of(l.format));
            if (l.group) FUZZ_CHECK(r.addr >= 1 && r.addr <= max_addr);
            ++seen;
        });
        p.feed(piece, [&](const fob::Command& c) { FUZZ_CHECK(c.n <= sizeof c.data); });
    }
    FUZZ_CHECK(d.stats().records == seen);
    FUZZ_CHECK(seen * l.bytes() <= rest.size());
    for (uint8_t b : rest.first(std::min<size_t>(rest.size(), 8))) {
        (void)fob::examine_reply_len(b);
        (void)fob::change_data_len(b);
        (void)fob::error_text(b);
    }
    return 0;
}

// XDF recordings (sessions/xdf/reader.cpp, xml.cpp: what `fovea replay` and
// `fovea plot` read; a file from anyone): any bytes are refused with an
// xdf::Error, or read as streams whose sizes agree with their headers. The
// reader never keeps more than the file holds, and a stream's labels are one
// per channel.
#include <cstddef>
#include <cstdint>

#include "fuzz_check.h"
#include "sessions/xdf/reader.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        const xdf::Recording r = xdf::parse({data, size});
        FUZZ_CHECK(r.bytes == size && r.bytes_read <= size);
        for (const xdf::Stream& s : r.streams) {
            FUZZ_CHECK(s.channel_count >= 1 && s.channel_count <= xdf::kMaxChannels);
            const size_t cells = s.sample_count() * s.channel_count;
            if (s.format == xdf::Format::string) FUZZ_CHECK(s.strings.size() == cells && s.values.empty());
            else FUZZ_CHECK(s.values.size() == cells && s.strings.empty());
            FUZZ_CHECK(cells <= size); // a cell takes at least a byte of the file
            FUZZ_CHECK(s.channel_labels().size() == s.channel_count);
        }
    } catch (const xdf::Error& e) {
        FUZZ_CHECK(e.what()[0] != 0);
    }
    return 0;
}

// SMI iView X lines (adaptors/smi/codec.*): the first line is the ET_FRM
// format (a default one when it does not parse), every further line a
// datagram line as the adaptor splits them. A sample that parses must
// encode, and what it encodes must parse again to the same text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.h"
#include "smi/codec.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view in(reinterpret_cast<const char*>(data), size);
    size_t nl = in.find('\n');
    smi::Format f;
    if (!smi::parse_format(in.substr(0, nl), f, nullptr))
        FUZZ_CHECK(smi::parse_format("%ET %TU %SX %SY %DX %DY %PD", f, nullptr));
    in = nl == std::string_view::npos ? std::string_view() : in.substr(nl + 1);
    std::string err;
    (void)smi::format_text(f);
    size_t i = 0;
    while (i < in.size()) {
        size_t j = in.find('\n', i);
        if (j == std::string_view::npos) j = in.size();
        std::string_view line = smi::trim(in.substr(i, j - i));
        i = j + 1;
        smi::Message m;
        if (smi::split_message(line, m)) FUZZ_CHECK(m.nargs >= 0 && m.nargs <= smi::Message::kMaxArgs);
        smi::Sample s;
        if (!smi::parse_sample(line, f, s, &err)) continue;
        char a[8192], b[8192];
        size_t na = smi::encode_sample(s, f, a);
        if (na == 0) continue; // too long for the buffer: said so, nothing written
        smi::Sample s2;
        FUZZ_CHECK(smi::parse_sample(std::string_view(a, na), f, s2, &err));
        size_t nb = smi::encode_sample(s2, f, b);
        FUZZ_CHECK(nb == na && std::string_view(a, na) == std::string_view(b, nb));
    }
    return 0;
}

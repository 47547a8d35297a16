// Text from outside (device bytes, names in a configuration, client requests)
// made safe for a log line: a NUL would cut the line short, a newline forge a
// second one, an ESC drive the operator's terminal. Bytes >= 0x80 (UTF-8)
// and printable ASCII pass unchanged.
#pragma once

#include <string>
#include <string_view>

namespace fovea {

inline bool needs_escape(unsigned char c) { return c < 0x20 || c == 0x7F; }

inline std::string escape_control(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (!needs_escape(c)) {
            out.push_back(ch);
            continue;
        }
        static constexpr char kHex[] = "0123456789abcdef";
        switch (c) {
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default: out += "\\x", out.push_back(kHex[c >> 4]), out.push_back(kHex[c & 15]); break;
        }
    }
    return out;
}

} // namespace fovea

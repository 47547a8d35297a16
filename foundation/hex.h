// A hexadecimal digit's value, for the text logs' byte fields (device logs,
// HID log headers, candump lines): -1 for anything else.
#pragma once

namespace fovea {

inline int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

} // namespace fovea

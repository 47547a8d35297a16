// Fault injection shared by the emulators; each fault is one flag
// (docs/devices.md lists them). Times are seconds since the emulator began
// streaming.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace fovea::sim {

struct Faults {
    int garbage_start = 0;       // random bytes before the first record
    double garbage_every_s = 0;  // a burst of 16 random bytes this often
    int drop_every = 0;          // drop one byte (serial) or datagram (UDP) every N records
    double stall_at_s = -1;      // go silent at this time ...
    int stall_ms = 0;            // ... for this long
    double disconnect_at_s = -1; // hang up (pty closed / tracker gone) at this time ...
    int reconnect_ms = 500;      // ... and come back after this long (new pty, same link)
    bool wrong_baud = false;     // every byte both ways garbled as at a mismatched baud
    int error_code = 0;          // device answers this error code (Flock: examine 10/16)
};

// Garbles a byte the way a receiver at the wrong baud rate would see it.
inline uint8_t wrong_baud_byte(uint8_t b) { return uint8_t(((b * 37u) + 11u) ^ 0x5Au) | uint8_t((b & 1u) << 7); }

inline void random_bytes(std::mt19937_64& rng, std::vector<uint8_t>& out, size_t n) {
    for (size_t i = 0; i < n; ++i) out.push_back(uint8_t(rng()));
}

} // namespace fovea::sim

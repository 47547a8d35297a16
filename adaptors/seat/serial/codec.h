// The SimTools / FlyPT "interface output" string, both ways (pure).
//
// A template is text with tokens: `<Axis1a>`..`<Axis6a>` (also b/c: the same
// value) = that axis scaled onto [0, 2^bits - 1] from [lo_deg, hi_deg];
// `<N>` (0..255) = the byte N; in feedback templates also `<Status>` (the
// device's status bits, kStatus*) and `<Fault>` (its fault code). Everything
// else is literal. Axis 1 is pitch, axis 2 roll; axes 3..6 carry 0 deg.
// Values are binary (ceil(bits/8) bytes, MSB first, as SMC3 and the FlyPT
// receivers read them), decimal (ASCII digits, unpadded) or hex (uppercase,
// ceil(bits/4) digits). Status and fault are 1 byte / up to 3 digits / 2
// hex digits. The host encodes its output and decodes the device's
// feedback; an emulator does the reverse with the same two functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/scale.h"

namespace fovea::seat_serial {

enum class Format { Binary, Decimal, Hex };
bool parse_format(std::string_view s, Format& f); // "binary" | "decimal" | "hex"

// Status bits in a feedback frame's <Status> value.
constexpr uint8_t kStatusEnabled = 0x01, kStatusHomed = 0x02, kStatusFault = 0x04, kStatusLimit = 0x08,
                  kStatusEstop = 0x10;

struct Token {
    enum Kind : uint8_t { Literal, Axis, Status, Fault } kind = Literal;
    uint8_t value = 0; // Literal: the byte; Axis: 0..5
};

struct Encoding {
    seat::RangeScale scale; // bits 8..16
    Format format = Format::Binary;
};

// A compiled template; false with a reason on a bad token. Status and Fault
// tokens only where allow_status (feedback templates).
bool compile(std::string_view text, std::vector<Token>& out, std::string* err, bool allow_status);
bool has_axis(const std::vector<Token>& t, int axis);

// One frame's values: degrees per axis, status bits and fault code.
struct Frame {
    double axis[6] = {0, 0, 0, 0, 0, 0};
    uint8_t status = 0;
    uint8_t fault = 0;
};

// Worst-case encoded length of a template.
size_t max_length(const std::vector<Token>& t, const Encoding& e);
// Encodes f into out (at least max_length bytes); returns the length.
size_t encode(const std::vector<Token>& t, const Encoding& e, const Frame& f, std::span<uint8_t> out);

// Stream decoder for one template: byte by byte, resynchronising at the
// next possible frame start after a mismatch (counted in bad()).
class Decoder {
public:
    Decoder(std::vector<Token> t, Encoding e) : t_(std::move(t)), e_(e) {}
    template <typename F> void feed(std::span<const uint8_t> bytes, F&& on_frame) {
        for (uint8_t b : bytes)
            if (step(b)) on_frame(static_cast<const Frame&>(cur_));
    }
    uint64_t bad() const { return bad_; }
    uint64_t frames() const { return frames_; }
    void reset() { i_ = 0, acc_ = 0, n_ = 0; }

private:
    bool step(uint8_t b);     // true when a frame completed with b
    bool value_byte(uint8_t b, bool& done, bool& reprocess);
    bool finish_value();
    void mismatch();
    std::vector<Token> t_;
    Encoding e_;
    size_t i_ = 0;   // token being matched
    uint32_t acc_ = 0;
    int n_ = 0;      // bytes/digits of the current value
    Frame cur_;
    uint64_t bad_ = 0, frames_ = 0;
};

} // namespace fovea::seat_serial

// SMI iView X Remote Command Language (devices.md §3), pure codec, no I/O.
// ASCII lines over UDP; fields split on runs of whitespace. An ET_SPL line's
// layout is the active ET_FRM format; in a binocular sample ('b') every
// per-eye field carries two values, left then right.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace fovea::smi {

enum class Tok : uint8_t {
    ET, TU, TS, SC,                 // once per sample
    SX, SY, DX, DY, EX, EY, EZ, CX, CY, PX, PY, PD, // per eye
    Count
};
constexpr int kTokCount = int(Tok::Count);
constexpr size_t kMaxTokens = 24;

bool per_eye(Tok t);
const char* tok_code(Tok t);     // "SX"
const char* tok_key(Tok t);      // decode key, e.g. "gaze_x_px" (docs/decode.md)

struct Format {
    Tok tok[kMaxTokens]{};
    uint8_t n = 0;
    bool has(Tok t) const;
};
// Parses "%ET %TU %SX %SY" (quotes allowed around it). False + *err on an
// unknown token or more than kMaxTokens tokens.
bool parse_format(std::string_view text, Format& f, std::string* err);
std::string format_text(const Format& f); // "%ET %TU ..."

struct Sample {
    char eye = 'b';          // 'l', 'r' or 'b' (from %ET; 'b' if absent)
    int64_t t_us = -1;       // %TU, or %TS * 1000
    bool has_tu = false, has_ts = false;
    int64_t t_ms = -1;
    double scene = 0;
    bool has_scene = false;
    double left[kTokCount]{}, right[kTokCount]{};
};

// Parses an "ET_SPL ..." line per f. Tolerates \r, \n and whitespace runs.
// False + *err on a short line, a bad number or a mismatched eye type.
bool parse_sample(std::string_view line, const Format& f, Sample& s, std::string* err);
// Writes the ET_SPL line for s (with '\n'); returns length, 0 if out is too small.
size_t encode_sample(const Sample& s, const Format& f, std::span<char> out);

// A split protocol line: command word and up to kMaxArgs arguments.
struct Message {
    static constexpr int kMaxArgs = 24;
    std::string_view cmd;
    std::string_view arg[kMaxArgs];
    int nargs = 0;
    std::string_view rest; // everything after the command word, trimmed
};
// Splits on whitespace runs; quoted arguments ("...") stay one argument.
bool split_message(std::string_view line, Message& m);

// Strips trailing \r\n, spaces.
std::string_view trim(std::string_view s);

} // namespace fovea::smi

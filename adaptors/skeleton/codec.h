// Skeleton codec: the pure half of a driver (no I/O, no clock), shared by the
// adaptor, an emulator and the tests. The made-up device speaks ASCII lines
//     G <device_us> <x_px> <y_px> <pupil_mm>\n
// and answers "S\n" (start) with "OK\n". Replace the grammar with your
// device's; keep the shape: bytes in, records or a reason out.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace fovea::skeleton {

struct Sample {
    int64_t device_us = 0;
    double x_px = 0, y_px = 0, pupil_mm = 0;
};

// One line without its '\n'. False (and *why, if given) on anything else.
bool parse_line(std::string_view line, Sample& out, std::string* why = nullptr);
std::string encode(const Sample& s); // with the '\n'

// Splits a byte stream into lines (a line longer than kMaxLine is garbage
// and dropped whole) and parses each. Allocation-free after construction:
// the callback is a template parameter, not a std::function, whose captures
// past 16 bytes would go to the heap on every feed().
class Decoder {
public:
    static constexpr size_t kMaxLine = 96;
    // on_sample(const Sample&) per good line; bad lines are counted, never thrown.
    template <typename F>
    void feed(std::span<const uint8_t> bytes, F&& on_sample) {
        for (uint8_t c : bytes) {
            if (c == '\n') {
                if (overflow_) ++bad_;
                else if (const Sample* s = line()) on_sample(*s);
                len_ = 0;
                overflow_ = false;
            } else if (len_ < kMaxLine) {
                buf_[len_++] = char(c);
            } else {
                overflow_ = true;
            }
        }
    }
    uint64_t good() const { return good_; }
    uint64_t bad() const { return bad_; }
    bool saw_ok() const { return saw_ok_; }

private:
    // The buffered line: its sample if it is a good gaze line, else nullptr
    // (counted bad, or the OK answer).
    const Sample* line();
    char buf_[kMaxLine + 1] = {};
    size_t len_ = 0;
    bool overflow_ = false, saw_ok_ = false;
    uint64_t good_ = 0, bad_ = 0;
    Sample last_;
};

} // namespace fovea::skeleton

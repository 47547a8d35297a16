// The lines of a text stream, each bounded while it is read: a file that is
// one endless line costs the bound, not the file (std::getline takes the
// whole line before a length check can refuse it). One buffer of the bound,
// allocated once.
#pragma once

#include <istream>
#include <memory>
#include <string_view>

namespace fovea {

class LineReader {
public:
    enum class Result { Line, End, TooLong };

    LineReader(std::istream& in, size_t max_line)
        : in_(in), max_(max_line), buf_(std::make_unique_for_overwrite<char[]>(max_line + 2)) {}

    // The next line (without its '\n') in line(), or End, or TooLong: more
    // than max_line bytes before the '\n' (line() then holds the start).
    Result next() {
        len_ = 0;
        // Room for one byte past the bound, so a line of max_line + 1 bytes
        // is told from one that fits.
        in_.getline(buf_.get(), std::streamsize(max_ + 2));
        const size_t got = size_t(in_.gcount()); // with the '\n' when one was taken
        if (got == 0 && in_.fail()) return Result::End;
        ++number_;
        if (in_.fail() && !in_.eof()) { // the buffer filled before a '\n'
            len_ = max_ + 1;
            return Result::TooLong;
        }
        len_ = in_.eof() ? got : got - 1;
        return len_ > max_ ? Result::TooLong : Result::Line;
    }
    std::string_view line() const { return {buf_.get(), len_}; }
    size_t number() const { return number_; } // of the line next() returned, from 1

private:
    std::istream& in_;
    size_t max_;
    std::unique_ptr<char[]> buf_;
    size_t len_ = 0, number_ = 0;
};

} // namespace fovea

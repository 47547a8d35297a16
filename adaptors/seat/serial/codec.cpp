#include "serial/codec.h"

#include <fmt/format.h>

namespace fovea::seat_serial {

bool parse_format(std::string_view s, Format& f) {
    if (s == "binary") f = Format::Binary;
    else if (s == "decimal") f = Format::Decimal;
    else if (s == "hex") f = Format::Hex;
    else return false;
    return true;
}

namespace {
bool is_value(const Token& t) { return t.kind != Token::Literal; }

// Bytes (binary) or digits (hex) of a value; 0 = variable (decimal).
int width(const Token& t, const Encoding& e) {
    const int bits = t.kind == Token::Axis ? e.scale.bits : 8;
    switch (e.format) {
    case Format::Binary: return (bits + 7) / 8;
    case Format::Hex: return (bits + 3) / 4;
    case Format::Decimal: return 0;
    }
    return 0;
}

int hex_digit(uint8_t b) {
    if (b >= '0' && b <= '9') return b - '0';
    if (b >= 'A' && b <= 'F') return b - 'A' + 10;
    if (b >= 'a' && b <= 'f') return b - 'a' + 10;
    return -1;
}
} // namespace

bool compile(std::string_view s, std::vector<Token>& out, std::string* err, bool allow_status) {
    out.clear();
    auto fail = [&](std::string m) {
        if (err) *err = std::move(m);
        return false;
    };
    for (size_t i = 0; i < s.size();) {
        if (s[i] != '<') {
            out.push_back({Token::Literal, uint8_t(s[i++])});
            continue;
        }
        const size_t j = s.find('>', i);
        if (j == std::string_view::npos) return fail(fmt::format("unclosed '<' at offset {}", i));
        const std::string_view tok = s.substr(i + 1, j - i - 1);
        if (tok.size() == 6 && tok.substr(0, 4) == "Axis" && tok[4] >= '1' && tok[4] <= '6' &&
            (tok[5] == 'a' || tok[5] == 'b' || tok[5] == 'c')) {
            out.push_back({Token::Axis, uint8_t(tok[4] - '1')});
        } else if (allow_status && tok == "Status") {
            out.push_back({Token::Status, 0});
        } else if (allow_status && tok == "Fault") {
            out.push_back({Token::Fault, 0});
        } else if (!tok.empty() && tok.size() <= 3 && tok.find_first_not_of("0123456789") == std::string_view::npos &&
                   std::stoi(std::string(tok)) <= 255) {
            out.push_back({Token::Literal, uint8_t(std::stoi(std::string(tok)))});
        } else {
            return fail(fmt::format("unknown token <{}> (expected <Axis1a>..<Axis6a>, <0>..<255>{})", tok,
                                    allow_status ? ", <Status>, <Fault>" : ""));
        }
        i = j + 1;
    }
    if (out.empty()) return fail("empty template");
    return true;
}

bool has_axis(const std::vector<Token>& t, int axis) {
    for (const Token& k : t)
        if (k.kind == Token::Axis && k.value == axis) return true;
    return false;
}

size_t max_length(const std::vector<Token>& t, const Encoding& e) {
    size_t n = 0;
    for (const Token& k : t) {
        if (!is_value(k)) ++n;
        else if (e.format == Format::Decimal) n += 10;
        else n += size_t(width(k, e));
    }
    return n;
}

size_t encode(const std::vector<Token>& t, const Encoding& e, const Frame& f, std::span<uint8_t> out) {
    size_t n = 0;
    auto put = [&](uint8_t b) {
        if (n < out.size()) out[n++] = b;
    };
    for (const Token& k : t) {
        if (!is_value(k)) {
            put(k.value);
            continue;
        }
        const uint32_t v = k.kind == Token::Axis ? e.scale.encode(f.axis[k.value]) : k.kind == Token::Status ? f.status : f.fault;
        const int w = width(k, e);
        if (e.format == Format::Binary) {
            for (int i = w - 1; i >= 0; --i) put(uint8_t(v >> (8 * i)));
        } else if (e.format == Format::Hex) {
            for (int i = w - 1; i >= 0; --i) put(uint8_t("0123456789ABCDEF"[(v >> (4 * i)) & 0xF]));
        } else {
            char d[12];
            int m = 0;
            uint32_t x = v;
            do d[m++] = char('0' + x % 10), x /= 10;
            while (x);
            while (m) put(uint8_t(d[--m]));
        }
    }
    return n;
}

void Decoder::mismatch() {
    ++bad_;
    reset();
}

bool Decoder::finish_value() {
    const Token& k = t_[i_];
    if (k.kind == Token::Axis) {
        if (acc_ > e_.scale.max_code()) return false;
        cur_.axis[k.value] = e_.scale.decode(acc_);
    } else {
        if (acc_ > 255) return false;
        (k.kind == Token::Status ? cur_.status : cur_.fault) = uint8_t(acc_);
    }
    ++i_, acc_ = 0, n_ = 0;
    return true;
}

// One byte of a value token. done: the value is complete; reprocess: b
// belongs to the next token (a decimal value ends at the first non-digit).
bool Decoder::value_byte(uint8_t b, bool& done, bool& reprocess) {
    const Token& k = t_[i_];
    const int w = width(k, e_);
    done = reprocess = false;
    if (e_.format == Format::Binary) {
        acc_ = (acc_ << 8) | b;
        done = ++n_ == w;
    } else if (e_.format == Format::Hex) {
        const int d = hex_digit(b);
        if (d < 0) return false;
        acc_ = (acc_ << 4) | uint32_t(d);
        done = ++n_ == w;
    } else if (b >= '0' && b <= '9') {
        if (++n_ > 9) return false;
        acc_ = acc_ * 10 + uint32_t(b - '0');
    } else {
        if (n_ == 0) return false;
        done = reprocess = true;
    }
    return true;
}

bool Decoder::step(uint8_t b) {
    for (int attempt = 0; attempt < 3; ++attempt) {
        const bool at_start = i_ == 0;
        const Token& k = t_[i_];
        bool ok, done = false, reprocess = false;
        if (!is_value(k)) {
            ok = b == k.value;
            if (ok) ++i_;
        } else {
            ok = value_byte(b, done, reprocess);
            if (ok && done) ok = finish_value();
        }
        if (!ok) {
            mismatch();
            if (at_start) return false;
            continue; // b may start the next frame
        }
        if (i_ == t_.size()) {
            ++frames_;
            reset();
            return true; // (a decimal value cannot end a template: compile() of feedback checks)
        }
        if (!reprocess) return false;
    }
    return false;
}

} // namespace fovea::seat_serial

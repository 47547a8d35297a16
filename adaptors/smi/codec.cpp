#include "codec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace fovea::smi {
namespace {

struct TokInfo {
    const char* code;
    const char* key;
    bool per_eye;
};
constexpr TokInfo kTok[kTokCount] = {
    {"ET", "eye", false},          {"TU", "t_us", false},         {"TS", "t_ms", false},
    {"SC", "scene", false},        {"SX", "gaze_x_px", true},     {"SY", "gaze_y_px", true},
    {"DX", "pupil_dx_px", true},   {"DY", "pupil_dy_px", true},   {"EX", "eye_x_mm", true},
    {"EY", "eye_y_mm", true},      {"EZ", "eye_z_mm", true},      {"CX", "cr_x_px", true},
    {"CY", "cr_y_px", true},       {"PX", "pupil_x_px", true},    {"PY", "pupil_y_px", true},
    {"PD", "pupil_d_mm", true},
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Next whitespace-separated field of s from *pos.
std::string_view next_field(std::string_view s, size_t* pos) {
    size_t i = *pos;
    while (i < s.size() && is_space(s[i])) ++i;
    size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    *pos = j;
    return s.substr(i, j - i);
}

bool to_double(std::string_view f, double* v) {
    if (f.empty()) return false;
    auto r = std::from_chars(f.data(), f.data() + f.size(), *v);
    return r.ec == std::errc() && r.ptr == f.data() + f.size() && std::isfinite(*v);
}

bool to_int64(std::string_view f, int64_t* v) {
    if (f.empty()) return false;
    auto r = std::from_chars(f.data(), f.data() + f.size(), *v);
    return r.ec == std::errc() && r.ptr == f.data() + f.size();
}

} // namespace

bool per_eye(Tok t) { return kTok[int(t)].per_eye; }
const char* tok_code(Tok t) { return kTok[int(t)].code; }
const char* tok_key(Tok t) { return kTok[int(t)].key; }

bool Format::has(Tok t) const {
    for (int i = 0; i < n; ++i)
        if (tok[i] == t) return true;
    return false;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
}

bool parse_format(std::string_view text, Format& f, std::string* err) {
    f = Format{};
    text = trim(text);
    if (text.size() >= 2 && text.front() == '"' && text.back() == '"')
        text = text.substr(1, text.size() - 2);
    size_t pos = 0;
    for (;;) {
        std::string_view fld = next_field(text, &pos);
        if (fld.empty()) break;
        if (fld.size() != 3 || fld[0] != '%') {
            if (err) *err = "format field '" + std::string(fld) + "' is not a %XX token";
            return false;
        }
        int found = -1;
        for (int t = 0; t < kTokCount; ++t)
            if (fld[1] == kTok[t].code[0] && fld[2] == kTok[t].code[1]) found = t;
        if (found < 0) {
            if (err) *err = "unknown format token '" + std::string(fld) + "'";
            return false;
        }
        if (f.n == kMaxTokens) {
            if (err) *err = "too many format tokens";
            return false;
        }
        f.tok[f.n++] = Tok(found);
    }
    if (f.n == 0) {
        if (err) *err = "empty format";
        return false;
    }
    return true;
}

std::string format_text(const Format& f) {
    std::string s;
    for (int i = 0; i < f.n; ++i) {
        if (i) s += ' ';
        s += '%';
        s += tok_code(f.tok[i]);
    }
    return s;
}

bool parse_sample(std::string_view line, const Format& f, Sample& s, std::string* err) {
    size_t pos = 0;
    std::string_view w = next_field(line, &pos);
    if (w != "ET_SPL") {
        if (err) *err = "not an ET_SPL line";
        return false;
    }
    s = Sample{};
    // Eye type decides how many values per-eye fields carry; it may come
    // after other fields (the RED default puts TU first), so look ahead.
    char eye = 'b';
    if (f.has(Tok::ET)) {
        size_t p2 = pos;
        for (int i = 0; i < f.n; ++i) {
            std::string_view v = next_field(line, &p2);
            if (v.empty()) break;
            if (f.tok[i] == Tok::ET) {
                if (v.size() != 1 || (v[0] != 'l' && v[0] != 'r' && v[0] != 'b')) {
                    if (err) *err = "eye type must be l, r or b, got '" + std::string(v) + "'";
                    return false;
                }
                eye = v[0];
                break;
            }
            if (per_eye(f.tok[i])) break; // values before ET are ambiguous; ET first is required then
        }
    }
    s.eye = eye;
    int per = eye == 'b' ? 2 : 1;
    for (int i = 0; i < f.n; ++i) {
        Tok t = f.tok[i];
        if (t == Tok::ET) {
            std::string_view v = next_field(line, &pos);
            if (v.size() != 1 || v[0] != eye) {
                if (err) *err = "eye type field out of place";
                return false;
            }
            continue;
        }
        if (t == Tok::TU || t == Tok::TS) {
            int64_t v;
            if (!to_int64(next_field(line, &pos), &v)) {
                if (err) *err = std::string("bad %") + tok_code(t) + " timestamp";
                return false;
            }
            if (t == Tok::TU) s.t_us = v, s.has_tu = true;
            else s.t_ms = v, s.has_ts = true;
            continue;
        }
        if (t == Tok::SC) {
            if (!to_double(next_field(line, &pos), &s.scene)) {
                if (err) *err = "bad %SC value";
                return false;
            }
            s.has_scene = true;
            continue;
        }
        for (int k = 0; k < per; ++k) {
            double v;
            std::string_view fld = next_field(line, &pos);
            if (!to_double(fld, &v)) {
                if (err)
                    *err = fld.empty() ? std::string("line too short at %") + tok_code(t)
                                       : std::string("bad number '") + std::string(fld) + "' at %" + tok_code(t);
                return false;
            }
            bool left = eye == 'l' || (eye == 'b' && k == 0);
            (left ? s.left : s.right)[int(t)] = v;
        }
    }
    if (!next_field(line, &pos).empty()) {
        if (err) *err = "more values than the format describes";
        return false;
    }
    if (!s.has_tu && s.has_ts) s.t_us = s.t_ms * 1000;
    return true;
}

size_t encode_sample(const Sample& s, const Format& f, std::span<char> out) {
    size_t n = 0;
    auto put = [&](const char* fmt, auto v) {
        if (n >= out.size()) return;
        int k = std::snprintf(out.data() + n, out.size() - n, fmt, v);
        n = k < 0 ? out.size() : std::min(out.size(), n + size_t(k));
    };
    put("%s", "ET_SPL");
    int per = s.eye == 'b' ? 2 : 1;
    for (int i = 0; i < f.n; ++i) {
        Tok t = f.tok[i];
        switch (t) {
        case Tok::ET: put(" %c", s.eye); break;
        case Tok::TU: put(" %lld", (long long)s.t_us); break;
        case Tok::TS: put(" %lld", (long long)(s.has_ts ? s.t_ms : s.t_us / 1000)); break;
        case Tok::SC: put(" %g", s.scene); break;
        default:
            for (int k = 0; k < per; ++k) {
                bool left = s.eye == 'l' || (s.eye == 'b' && k == 0);
                double v = (left ? s.left : s.right)[int(t)];
                if (t == Tok::SX || t == Tok::SY) put(" %.0f", v);
                else put(" %.3f", v);
            }
        }
    }
    put("%s", "\n");
    return n >= out.size() ? 0 : n;
}

bool split_message(std::string_view line, Message& m) {
    m = Message{};
    line = trim(line);
    size_t pos = 0;
    m.cmd = next_field(line, &pos);
    if (m.cmd.empty()) return false;
    m.rest = trim(line.substr(pos));
    while (m.nargs < Message::kMaxArgs) {
        while (pos < line.size() && is_space(line[pos])) ++pos;
        if (pos >= line.size()) break;
        if (line[pos] == '"') {
            size_t e = line.find('"', pos + 1);
            if (e == std::string_view::npos) e = line.size();
            m.arg[m.nargs++] = line.substr(pos + 1, e - pos - 1);
            pos = e + 1;
        } else {
            m.arg[m.nargs++] = next_field(line, &pos);
        }
    }
    return true;
}

} // namespace fovea::smi

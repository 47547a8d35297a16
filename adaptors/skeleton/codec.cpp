#include "skeleton/codec.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace fovea::skeleton {

namespace {

bool fail(std::string* why, const char* what) {
    if (why) *why = what;
    return false;
}

// Next space-separated field of line from pos.
std::string_view field(std::string_view line, size_t& pos) {
    while (pos < line.size() && line[pos] == ' ') ++pos;
    size_t end = line.find(' ', pos);
    if (end == std::string_view::npos) end = line.size();
    std::string_view f = line.substr(pos, end - pos);
    pos = end;
    return f;
}

template <class T>
bool number(std::string_view f, T& out) {
    auto r = std::from_chars(f.data(), f.data() + f.size(), out);
    return r.ec == std::errc() && r.ptr == f.data() + f.size();
}

} // namespace

bool parse_line(std::string_view line, Sample& out, std::string* why) {
    size_t pos = 0;
    if (field(line, pos) != "G") return fail(why, "not a gaze line (expected \"G ...\")");
    Sample s;
    if (!number(field(line, pos), s.device_us)) return fail(why, "bad device time");
    if (!number(field(line, pos), s.x_px) || !number(field(line, pos), s.y_px)) return fail(why, "bad gaze x/y");
    if (!number(field(line, pos), s.pupil_mm)) return fail(why, "bad pupil");
    if (!field(line, pos).empty()) return fail(why, "extra fields");
    // Untrusted bytes: a number that parses is not yet a sane one.
    if (!std::isfinite(s.x_px) || !std::isfinite(s.y_px)) return fail(why, "gaze not finite");
    if (std::fabs(s.x_px) > 1e5 || std::fabs(s.y_px) > 1e5) return fail(why, "gaze out of range");
    if (!std::isfinite(s.pupil_mm) || s.pupil_mm < 0 || s.pupil_mm > 20) return fail(why, "pupil out of range");
    out = s;
    return true;
}

std::string encode(const Sample& s) {
    char b[Decoder::kMaxLine + 2];
    int n = std::snprintf(b, sizeof b, "G %lld %.2f %.2f %.3f\n", static_cast<long long>(s.device_us), s.x_px,
                          s.y_px, s.pupil_mm);
    return std::string(b, size_t(n));
}

const Sample* Decoder::line() {
    std::string_view l(buf_, len_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    if (l == "OK") {
        saw_ok_ = true;
        return nullptr;
    }
    if (!parse_line(l, last_)) {
        ++bad_;
        return nullptr;
    }
    ++good_;
    return &last_;
}

} // namespace fovea::skeleton

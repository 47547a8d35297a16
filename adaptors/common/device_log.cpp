#include "device_log.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>

#include "foundation/hex.h"

namespace fovea {
namespace {

bool printable_text(std::span<const uint8_t> b) {
    for (uint8_t c : b)
        if (!((c >= 0x20 && c < 0x7f) || c == '\n' || c == '\r' || c == '\t')) return false;
    return !b.empty();
}

// Parses the C-escaped string starting at s[i] == '"'.
bool parse_cstring(const std::string& s, size_t i, std::vector<uint8_t>& out, std::string* err) {
    ++i;
    while (i < s.size() && s[i] != '"') {
        char c = s[i++];
        if (c != '\\') {
            out.push_back(uint8_t(c));
            continue;
        }
        if (i >= s.size()) break;
        char e = s[i++];
        switch (e) {
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 't': out.push_back('\t'); break;
        case '\\': out.push_back('\\'); break;
        case '"': out.push_back('"'); break;
        case 'x': {
            int h = i + 1 < s.size() ? hex_digit(s[i]) : -1, l = i + 1 < s.size() ? hex_digit(s[i + 1]) : -1;
            if (h < 0 || l < 0) {
                if (err) *err = "bad \\x escape";
                return false;
            }
            out.push_back(uint8_t(h * 16 + l));
            i += 2;
            break;
        }
        default:
            if (err) *err = fmt::format("unknown escape \\{}", e);
            return false;
        }
    }
    if (i >= s.size()) {
        if (err) *err = "unterminated string";
        return false;
    }
    return true;
}

} // namespace

std::map<std::string, std::string> parse_settings(const std::string& s) {
    std::map<std::string, std::string> m;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && s[i] == ' ') ++i;
        size_t j = s.find(' ', i);
        if (j == std::string::npos) j = s.size();
        std::string kv = s.substr(i, j - i);
        size_t eq = kv.find('=');
        if (!kv.empty()) {
            if (eq == std::string::npos) m[kv] = "";
            else m[kv.substr(0, eq)] = kv.substr(eq + 1);
        }
        i = j;
    }
    return m;
}

std::string format_settings(const std::map<std::string, std::string>& m) {
    std::string out;
    for (auto& [k, v] : m) {
        if (!out.empty()) out += ' ';
        out += k + "=" + v;
    }
    return out;
}

DeviceLogWriter::DeviceLogWriter(const std::string& path, const LogHeader& h, bool text_payload)
    : path_(path), start_(h.mono_start_ns), text_(text_payload) {
    // A UniqueFile: the header's throws below must not leak the FILE.
    f_.reset(std::fopen(path.c_str(), "w"));
    if (!f_) throw std::runtime_error(fmt::format("{}: cannot create log: {}", path, std::strerror(errno)));
    char date[32];
    std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    fmt::print(f_.get(), "# Fovea-Device-Log: {}\n# Device: {}\n# Transport: {}\n# Settings: {}\n",
               h.version, h.device, h.transport, format_settings(h.settings));
    if (!h.fields.count("Date")) fmt::print(f_.get(), "# Date: {}\n", date);
    for (auto& [k, v] : h.fields) fmt::print(f_.get(), "# {}: {}\n", k, v);
    fmt::print(f_.get(), "# Monotonic-Start-ns: {}\n", start_);
    if (std::fflush(f_.get()) != 0)
        throw std::runtime_error(fmt::format("{}: cannot write log header: {}", path, std::strerror(errno)));
    good_ = std::ftell(f_.get());
    ends_[n_ends_++] = good_;
    line_.reserve(4096);
}

// The disk is full (or the file system failed): the log ends at its last
// whole line with one line saying why; the device streams on without it.
void DeviceLogWriter::stop(int64_t t, int err) {
    failed_ = true;
    failure_ = fmt::format("write failed at byte {}: {}", good_, std::strerror(err));
    const int fd = fileno(f_.get());
    const std::string why = fmt::format("# Stopped: {} ns after start, {}; the log ends here, the device kept "
                                        "streaming\n", t - start_, failure_);
    // A partial line goes; if even the reason does not fit after the last
    // whole line, the last few lines make room for it (the reason matters
    // more than they do): the newest line end where it fits.
    auto fits = [&](off_t end) {
        return ftruncate(fd, end) == 0 && pwrite(fd, why.data(), why.size(), end) == ssize_t(why.size());
    };
    bool done = fits(good_);
    for (size_t k = 1; !done && k <= std::min(n_ends_, ends_.size()); ++k) done = fits(ends_[(n_ends_ - k) % ends_.size()]);
    if (!done) (void)!ftruncate(fd, good_); // not even that: the log ends at its last whole line
    std::fprintf(stderr, "fovead: device log %s: %s (the device keeps streaming)\n", path_.c_str(), failure_.c_str());
}

void DeviceLogWriter::write(int64_t t, LogDir dir, std::span<const uint8_t> b) {
    static const char* kHex = "0123456789abcdef";
    line_.clear();
    int64_t d = t - start_;
    char head[48];
    int n = std::snprintf(head, sizeof head, "%s%" PRId64 ".%09" PRId64 " %c ", d < 0 ? "-" : "",
                          (d < 0 ? -d : d) / 1000000000, (d < 0 ? -d : d) % 1000000000, char(dir));
    line_.append(head, size_t(n));
    if (dir == LogDir::Event) {
        line_.append(reinterpret_cast<const char*>(b.data()), b.size());
    } else if (text_ && printable_text(b)) {
        line_ += '"';
        for (uint8_t c : b) {
            switch (c) {
            case '\n': line_ += "\\n"; break;
            case '\r': line_ += "\\r"; break;
            case '\t': line_ += "\\t"; break;
            case '\\': line_ += "\\\\"; break;
            case '"': line_ += "\\\""; break;
            default: line_ += char(c);
            }
        }
        line_ += '"';
    } else {
        for (size_t i = 0; i < b.size(); ++i) {
            if (i) line_ += ' ';
            line_ += kHex[b[i] >> 4];
            line_ += kHex[b[i] & 15];
        }
    }
    line_ += '\n';
    if (failed_) return;
    // Unbuffered (the header was flushed): a short write is seen at once.
    size_t off = 0;
    while (off < line_.size()) {
        ssize_t n = ::pwrite(fileno(f_.get()), line_.data() + off, line_.size() - off, good_ + off_t(off));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return stop(t, n < 0 ? errno : ENOSPC);
        off += size_t(n);
    }
    ends_[n_ends_++ % ends_.size()] = good_; // where the line before this one ended
    good_ += off_t(line_.size());
}

void DeviceLogWriter::event(int64_t t, const char* word) {
    write(t, LogDir::Event, std::span(reinterpret_cast<const uint8_t*>(word), std::strlen(word)));
}

bool parse_log_line(const std::string& s, LogEntry& e, std::string* err) {
    e.bytes.clear();
    // Time: [-]SECONDS.NANOS
    size_t i = 0;
    bool neg = false;
    if (i < s.size() && s[i] == '-') neg = true, ++i;
    int64_t sec = 0, ns = 0;
    size_t d0 = i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])) && i - d0 < 12)
        sec = sec * 10 + (s[i++] - '0');
    if (i == d0 || i >= s.size() || s[i] != '.') {
        if (err) *err = "expected a time SECONDS.NANOSECONDS";
        return false;
    }
    ++i;
    int digits = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])) && digits < 9)
        ns = ns * 10 + (s[i++] - '0'), ++digits;
    while (digits < 9) ns *= 10, ++digits;
    // Up to 12 digits are read, but only about 9.2e9 s fit int64 ns: refuse
    // the rest instead of overflowing (undefined behaviour on a log's bytes).
    if (sec > (INT64_MAX - ns) / 1000000000) {
        if (err) *err = "time does not fit in 64-bit nanoseconds";
        return false;
    }
    e.t_ns = (neg ? -1 : 1) * (sec * 1000000000 + ns);
    if (i + 2 >= s.size() || s[i] != ' ' || (s[i + 1] != '<' && s[i + 1] != '>' && s[i + 1] != '!') ||
        s[i + 2] != ' ') {
        if (err) *err = "expected ' < ', ' > ' or ' ! ' after the time";
        return false;
    }
    e.dir = LogDir(s[i + 1]);
    i += 3;
    if (e.dir == LogDir::Event) {
        e.bytes.assign(s.begin() + long(i), s.end());
        return true;
    }
    if (i < s.size() && s[i] == '"') return parse_cstring(s, i, e.bytes, err);
    while (i < s.size()) {
        if (s[i] == ' ') {
            ++i;
            continue;
        }
        int h = hex_digit(s[i]), l = i + 1 < s.size() ? hex_digit(s[i + 1]) : -1;
        if (h < 0 || l < 0) {
            if (err) *err = fmt::format("bad hex byte at column {}", i + 1);
            return false;
        }
        e.bytes.push_back(uint8_t(h * 16 + l));
        i += 2;
    }
    return true;
}

DeviceLogReader::DeviceLogReader(const std::string& path) : path_(path) {
    // A UniqueFile: a throw below skips the destructor, and a raw FILE* kept
    // every refused file's descriptor open (found by fuzz/fuzz_device_log.cpp).
    f_.reset(std::fopen(path.c_str(), "r"));
    if (!f_) throw std::runtime_error(fmt::format("{}: cannot open log: {}", path, std::strerror(errno)));
    std::string line;
    bool first = true;
    while (read_line(line)) {
        if (line.empty()) continue;
        if (line[0] != '#') {
            pending_ = line;
            have_pending_ = true;
            break;
        }
        size_t colon = line.find(':');
        if (colon == std::string::npos || line.size() < 2) continue; // a plain comment
        std::string key = line.substr(1, colon - 1), val = line.substr(colon + 1);
        while (!key.empty() && key.front() == ' ') key.erase(0, 1);
        while (!val.empty() && val.front() == ' ') val.erase(0, 1);
        if (first && key != "Fovea-Device-Log")
            throw std::runtime_error(fmt::format("{}:{}: not a Fovea device log (expected '# Fovea-Device-Log: 1')", path, line_no_));
        first = false;
        if (key == "Fovea-Device-Log") {
            if (val != "1")
                throw std::runtime_error(fmt::format("{}:{}: unsupported log version '{}'", path, line_no_, val));
        } else if (key == "Device") h_.device = val;
        else if (key == "Transport") h_.transport = val;
        else if (key == "Settings") h_.settings = parse_settings(val);
        else if (key == "Monotonic-Start-ns") h_.mono_start_ns = std::strtoll(val.c_str(), nullptr, 10);
        else {
            h_.fields[key] = val;
            h_.field_lines[key] = line_no_;
        }
    }
    if (first) throw std::runtime_error(fmt::format("{}: empty file, not a Fovea device log", path));
    if (h_.device.empty()) throw std::runtime_error(fmt::format("{}: header has no '# Device:' line", path));
}

bool DeviceLogReader::read_line(std::string& out) {
    out.clear();
    int c;
    bool any = false;
    while ((c = std::fgetc(f_.get())) != EOF) {
        any = true;
        if (c == '\n') break;
        if (out.size() >= kMaxLine)
            throw std::runtime_error(fmt::format("{}:{}: line longer than {} bytes", path_, line_no_ + 1, kMaxLine));
        out += char(c);
    }
    if (any) ++line_no_;
    if (!out.empty() && out.back() == '\r') out.pop_back();
    return any;
}

std::optional<LogEntry> DeviceLogReader::next() {
    std::string line;
    for (;;) {
        if (have_pending_) {
            line = std::move(pending_);
            have_pending_ = false;
        } else if (!read_line(line)) {
            return std::nullopt;
        }
        if (line.empty() || line[0] == '#') continue;
        LogEntry e;
        std::string err;
        if (!parse_log_line(line, e, &err))
            throw std::runtime_error(fmt::format("{}:{}: {}", path_, line_no_, err));
        return e;
    }
}

} // namespace fovea

#include "canopen/candump_log.h"

#include <cinttypes>
#include <cstring>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "foundation/clock.h"
#include "foundation/hex.h"
#include "foundation/line_reader.h"

namespace fovea::seat_canopen {

namespace {
int64_t realtime_ns() {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
} // namespace

CandumpWriter::CandumpWriter(const std::string& path, const LogHeader& h, std::string channel)
    : channel_(std::move(channel)) {
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw std::runtime_error(fmt::format("{}: cannot create the CAN log: {}", path, std::strerror(errno)));
    mono_to_real_ns_ = realtime_ns() - mono_ns();
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    fmt::print(f_, "# Fovea-Device-Log: 1\n# Device: {}\n# Transport: can\n", h.device);
    if (!h.settings.empty()) fmt::print(f_, "# Settings: {}\n", format_settings(h.settings));
    fmt::print(f_, "# Date: {}\n", date);
    for (const auto& [k, v] : h.fields) fmt::print(f_, "# {}: {}\n", k, v);
    std::fflush(f_);
}

CandumpWriter::~CandumpWriter() {
    if (f_) std::fclose(f_);
}

void CandumpWriter::frame(int64_t t_mono_ns, const CanFrame& f, bool tx) {
    if (failed_) return;
    const int64_t t = t_mono_ns + mono_to_real_ns_;
    char data[17];
    const uint8_t len = f.len > 8 ? 8 : f.len;
    for (uint8_t i = 0; i < len; ++i) std::snprintf(data + 2 * i, 3, "%02X", f.data[i]);
    data[2 * len] = 0;
    // One fprintf per frame: a line is whole or absent (a full disk stops the log).
    if (std::fprintf(f_, "(%010" PRId64 ".%06" PRId64 ") %s %03X#%s %c\n", t / 1'000'000'000,
                     (t % 1'000'000'000) / 1000, channel_.c_str(), unsigned(f.id & 0x7FF), data, tx ? 'T' : 'R') < 0 ||
        std::fflush(f_) != 0)
        failed_ = true;
}

void CandumpWriter::event(const char* word) {
    if (failed_) return;
    if (std::fprintf(f_, "# ! %s\n", word) < 0 || std::fflush(f_) != 0) failed_ = true;
}

bool parse_candump_line(const std::string& line, CandumpEntry& e, std::string* err) {
    auto fail = [&](const char* why) {
        if (err) *err = why;
        return false;
    };
    // Digits only (sscanf's %lld took signs, blanks and 19-digit seconds
    // whose nanoseconds overflow int64): up to 10 digits of seconds, as
    // candump writes them, and exactly 6 of microseconds.
    size_t i = 0;
    auto digits = [&](size_t most, int64_t& v) {
        const size_t from = i;
        v = 0;
        while (i < line.size() && i - from < most && line[i] >= '0' && line[i] <= '9') v = v * 10 + (line[i++] - '0');
        return i - from;
    };
    int64_t sec = 0, usec = 0;
    if (line.empty() || line[0] != '(') return fail("expected \"(SECONDS.MICROSECONDS) CHANNEL ID#DATA\"");
    ++i;
    if (digits(10, sec) == 0 || i >= line.size() || line[i] != '.')
        return fail("the timestamp is (SECONDS.MICROSECONDS): 1 to 10 digits of seconds, a dot");
    ++i;
    if (digits(6, usec) != 6 || i >= line.size() || line[i] != ')') return fail("the timestamp needs 6 decimal places");
    ++i;
    if (sec > INT64_MAX / 1'000'000'000 - 1) return fail("the time does not fit in 64-bit nanoseconds");
    auto skip_ws = [&] {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    };
    skip_ws();
    const size_t ch = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i == ch) return fail("no channel");
    skip_ws();
    const size_t hash = line.find('#', i);
    if (hash == std::string::npos) return fail("no ID#DATA");
    const std::string id = line.substr(i, hash - i);
    if (id.size() != 3) return fail("not a standard 11-bit identifier (3 hex digits)");
    uint32_t v = 0;
    for (char c : id) {
        const int h = hex_digit(c);
        if (h < 0) return fail("bad hex in the identifier");
        v = v * 16 + uint32_t(h);
    }
    if (v > 0x7FF) return fail("identifier above 0x7FF");
    e = CandumpEntry{};
    e.t_ns = sec * 1'000'000'000 + usec * 1000;
    e.frame.id = v;
    i = hash + 1;
    if (i < line.size() && (line[i] == '#' || line[i] == 'R' || line[i] == 'r')) return fail("CAN FD and remote frames are not CANopen's");
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') {
        const int h = hex_digit(line[i]), l = i + 1 < line.size() ? hex_digit(line[i + 1]) : -1;
        if (h < 0 || l < 0) return fail("bad hex in the data");
        if (e.frame.len == 8) return fail("more than 8 data bytes");
        e.frame.data[e.frame.len++] = uint8_t(h * 16 + l);
        i += 2;
    }
    skip_ws();
    e.tx = false;
    if (i < line.size()) {
        const char d = line[i];
        if (d == 'T' || d == 't') e.tx = true;
        else if (d != 'R' && d != 'r') return fail("the direction is T or R");
    }
    return true;
}

bool looks_like_candump(const std::string& path) {
    std::ifstream in(path);
    LineReader lines(in, DeviceLogReader::kMaxLine);
    for (LineReader::Result r; (r = lines.next()) != LineReader::Result::End;) {
        const std::string_view l = lines.line(); // a line too long: its start decides alike
        if (l.starts_with("# Transport: can")) return true;
        if (!l.empty() && l[0] == '(') return true;
        if (!l.empty() && l[0] != '#') return false;
        if (r == LineReader::Result::TooLong) return false; // a comment past the bound: nothing of ours
    }
    return false;
}

CandumpLog read_candump_log(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
    CandumpLog log;
    log.header.transport = "can";
    int64_t t0 = -1;
    LineReader lines(in, DeviceLogReader::kMaxLine); // bounded while reading: one endless line costs 1 MiB
    std::string l;
    for (LineReader::Result r; (r = lines.next()) != LineReader::Result::End;) {
        const size_t no = lines.number();
        if (r == LineReader::Result::TooLong)
            throw std::runtime_error(fmt::format("{}:{}: line longer than {} bytes", path, no, DeviceLogReader::kMaxLine));
        l.assign(lines.line());
        if (!l.empty() && l.back() == '\r') l.pop_back();
        if (l.empty()) continue;
        if (l[0] == '#') {
            if (l.rfind("# ! ", 0) == 0) {
                CandumpEntry e;
                e.kind = CandumpEntry::Kind::Event;
                e.event = l.substr(4);
                e.t_ns = log.entries.empty() ? 0 : log.entries.back().t_ns;
                log.entries.push_back(std::move(e));
                continue;
            }
            const size_t colon = l.find(": ");
            if (colon == std::string::npos || colon < 3) continue; // free comment
            const std::string key = l.substr(2, colon - 2), val = l.substr(colon + 2);
            if (key == "Device") log.header.device = val;
            else if (key == "Transport") log.header.transport = val;
            else if (key == "Settings") log.header.settings = parse_settings(val);
            else if (key != "Fovea-Device-Log") log.header.fields[key] = val;
            continue;
        }
        CandumpEntry e;
        std::string why;
        if (!parse_candump_line(l, e, &why)) throw std::runtime_error(fmt::format("{}:{}: {}", path, no, why));
        if (t0 < 0) t0 = e.t_ns;
        e.t_ns -= t0;
        if (!log.entries.empty() && e.t_ns < log.entries.back().t_ns)
            throw std::runtime_error(fmt::format("{}:{}: time runs backwards", path, no));
        if (log.entries.size() >= 10'000'000)
            throw std::runtime_error(fmt::format("{}:{}: too large (over 10 million frames)", path, no));
        log.entries.push_back(e);
    }
    return log;
}

} // namespace fovea::seat_canopen

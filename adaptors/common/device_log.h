// Raw device logs: what a device said and what the host said to it, with
// direction and CLOCK_MONOTONIC time, in a self-describing text file (gpsd's
// "# Name:" headers are the model). fovead writes them, fovea-sim replays
// them, tests/data/devices/*.log are regression inputs.
//
//   # Fovea-Device-Log: 1
//   # Device: iscan
//   # Transport: serial            (or: udp)
//   # Settings: baud=115200 words=pupil_h,pupil_v
//   # Date: 2026-12-15T00:20:00Z
//   # Monotonic-Start-ns: 123456789
//   # Notes: free text
//   0.000000000 > 80               host -> device, hex bytes
//   0.004166667 < 44 44 10 00 ...  device -> host
//   0.010000000 < "ET_SPL b 1 2\n" the same, as a C-escaped string
//   1.250000000 ! hangup           an event (hangup, reopen)
//
// Times are seconds since Monotonic-Start-ns. See docs/devices.md.
#pragma once

#include <sys/types.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "foundation/unique_file.h"

namespace fovea {

enum class LogDir : char { ToHost = '<', ToDevice = '>', Event = '!' };

struct LogEntry {
    int64_t t_ns = 0; // since the log's start
    LogDir dir = LogDir::ToHost;
    std::vector<uint8_t> bytes; // payload, or the event word for Event
    std::string event() const { return std::string(bytes.begin(), bytes.end()); }
};

struct LogHeader {
    int version = 1;
    std::string device;    // "iscan", "smi", "fob", "hid", "mouse"
    std::string transport; // "serial" or "udp"
    std::map<std::string, std::string> settings; // from "Settings: k=v k=v"
    std::map<std::string, std::string> fields;   // every other "# Key: value"
    std::map<std::string, size_t> field_lines;   // the line each field was read from (DeviceLogReader)
    int64_t mono_start_ns = 0;
};

// Parses "k=v k=v" (no spaces inside values) into a map.
std::map<std::string, std::string> parse_settings(const std::string& s);
std::string format_settings(const std::map<std::string, std::string>& m);

class DeviceLogWriter {
public:
    // Creates (truncates) path and writes the header; throws std::runtime_error.
    // text_payload: write printable payloads as C strings (line protocols).
    DeviceLogWriter(const std::string& path, const LogHeader& h, bool text_payload);
    DeviceLogWriter(const DeviceLogWriter&) = delete;
    DeviceLogWriter& operator=(const DeviceLogWriter&) = delete;

    // t_mono_ns is absolute CLOCK_MONOTONIC. No allocation after warm-up.
    void write(int64_t t_mono_ns, LogDir dir, std::span<const uint8_t> bytes);
    void event(int64_t t_mono_ns, const char* word);
    const std::string& path() const { return path_; }
    // A write failed (disk full): nothing more is written; the log's last
    // line ("# Stopped: ...") and failure() say why.
    bool failed() const { return failed_; }
    const std::string& failure() const { return failure_; }

private:
    void stop(int64_t t_mono_ns, int err);

    std::string path_;
    UniqueFile f_;
    off_t good_ = 0;      // end of the last whole line written
    std::array<off_t, 64> ends_{}; // ends of the lines before it (room for the reason on a full disk)
    size_t n_ends_ = 0;
    bool failed_ = false;
    std::string failure_;
    int64_t start_ = 0;
    bool text_;
    std::string line_;
};

// Streams entries from a log. Errors name file:line and what was wrong.
class DeviceLogReader {
public:
    explicit DeviceLogReader(const std::string& path); // throws std::runtime_error
    DeviceLogReader(const DeviceLogReader&) = delete;
    DeviceLogReader& operator=(const DeviceLogReader&) = delete;

    const LogHeader& header() const { return h_; }
    // Next entry, or nullopt at the end. Throws std::runtime_error on a bad line.
    std::optional<LogEntry> next();

    static constexpr size_t kMaxLine = 1 << 20;

private:
    bool read_line(std::string& out);
    std::string path_;
    UniqueFile f_;
    LogHeader h_;
    size_t line_no_ = 0;
    std::string pending_; // first entry line read while parsing the header
    bool have_pending_ = false;
};

// Parses one entry line ("T DIR PAYLOAD"); error text in *err on failure.
bool parse_log_line(const std::string& line, LogEntry& e, std::string* err);

} // namespace fovea

// Raw logs of CAN traffic in candump's log-file format (can-utils
// `candump -l`, python-can's CanutilsLogReader, `canplayer`):
//
//   # Fovea-Device-Log: 1                 header: comment lines, as in the
//   # Device: seat_canopen                other device logs (docs/devices.md)
//   # Transport: can
//   # Fovea-Config: { driver = "seat_canopen", ... }
//   (1766190000.123456) unix0 601#2F60600008000000 T    frame sent by the host
//   (1766190000.124020) unix0 581#6060600000000000 R    frame received
//   # ! close                              an event (reopen, close)
//
// Times are CLOCK_REALTIME seconds as candump writes them; T/R is the
// direction suffix python-can writes and reads (is_rx). canplayer skips the
// comment lines; python-can's reader does not, so strip them first.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "canopen/codec.h"
#include "device_log.h"

namespace fovea::seat_canopen {

class CandumpWriter {
public:
    // Creates (truncates) path and writes the header; throws std::runtime_error.
    CandumpWriter(const std::string& path, const LogHeader& h, std::string channel);
    ~CandumpWriter();
    CandumpWriter(const CandumpWriter&) = delete;
    CandumpWriter& operator=(const CandumpWriter&) = delete;
    // t_mono_ns: CLOCK_MONOTONIC of the send or receive. tx: sent by the host.
    void frame(int64_t t_mono_ns, const CanFrame& f, bool tx);
    void event(const char* word);
    bool failed() const { return failed_; }

private:
    std::FILE* f_ = nullptr;
    std::string channel_;
    int64_t mono_to_real_ns_ = 0;
    bool failed_ = false;
};

struct CandumpEntry {
    enum class Kind { Frame, Event } kind = Kind::Frame;
    int64_t t_ns = 0; // frames: since the first frame of the log
    CanFrame frame;
    bool tx = true;   // sent by the host ("T"); "R" or none: received
    std::string event;
};

struct CandumpLog {
    LogHeader header;
    std::vector<CandumpEntry> entries;
};

// True if the file's first line that is not a comment is a candump frame
// line, or it has "# Transport: can".
bool looks_like_candump(const std::string& path);
// Reads a whole log (at most 10 million frames); throws std::runtime_error
// naming file:line and the fault.
CandumpLog read_candump_log(const std::string& path);
// One frame line "(SEC.USEC) CHANNEL ID#DATA [T|R]"; t_ns absolute.
bool parse_candump_line(const std::string& line, CandumpEntry& e, std::string* err);

} // namespace fovea::seat_canopen

// Records Fovea streams to an XDF file as LabRecorder would: one XDF stream
// per Fovea stream (channels from sessions/channels), the daemon's
// configuration and active calibration in every stream header, a clock
// offset per stream every 5 s (0: the daemon and the recorder share
// CLOCK_MONOTONIC), a boundary chunk every 10 s, footers at the end.
//
// Crash safety: every flush_interval (50 ms by default) the new samples of
// each stream become one Samples chunk, written with one write() and made
// durable with fdatasync, so a recorder killed at any moment (SIGKILL, power
// loss after the sync) leaves a file that ends on a whole chunk, at most one
// interval behind. A failed write (disk full, I/O error) is reported and
// retried every interval while the samples stay buffered in memory, up to
// max_buffer bytes; past that the recording stops with an error.
#pragma once

#include "sessions/channels/stream_meta.h"
#include "sessions/xdf/writer.h"

#include "fovea/fovea.hpp"

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace fovea::sessions {

struct RecordOptions {
    std::string path;
    std::vector<std::string> streams; // names; empty: every stream of the daemon
    std::chrono::milliseconds flush_interval{50};
    bool sync = true;                 // fdatasync after every flush
    size_t max_buffer = 64u << 20;    // bytes held while the disk refuses them
};

struct StreamProgress {
    std::string name;
    uint64_t samples = 0;
    uint64_t lost = 0; // records the ring overwrote before the recorder read them
    uint64_t restarts = 0; // daemon restarts seen (seq starts again at 0)
};

struct RecordProgress {
    double seconds = 0;
    uint64_t bytes_on_file = 0;
    size_t bytes_buffered = 0;
    std::vector<StreamProgress> streams;
    std::string disk_error; // the last failed write, empty while writes succeed
};

class Recorder {
  public:
    // Resolves and subscribes the streams (an unknown name throws, naming the
    // known ones), writes and syncs the headers.
    Recorder(Client &client, RecordOptions opt);
    ~Recorder();

    // Waits up to wait_ms for new records, takes every stream's new records
    // and writes when the flush interval has passed. Returns false when the
    // daemon went away (finish() still closes the file properly).
    bool step(int wait_ms);
    // The last flush, footers, fdatasync, close. Throws on a disk error.
    void finish();
    RecordProgress progress() const;
    // Streams an every-stream recording leaves out, as "NAME (record type N)":
    // their record type has no XDF channel layout (actuator state, so far).
    const std::vector<std::string> &not_recorded() const { return not_recorded_; }
    // Wall time of each write + fdatasync, ms (for `fovea bench sessions`).
    const std::vector<float> &flush_ms() const { return flush_ms_; }

  private:
    struct Source;
    void flush();
    void take(Source &s);
    void take_latest(Source &s);
    void append(Source &s, const uint8_t *record);

    Client &client_;
    RecordOptions opt_;
    std::unique_ptr<xdf::Writer> writer_;
    std::vector<std::unique_ptr<Source>> sources_;
    std::chrono::steady_clock::time_point start_, last_flush_, last_offset_, last_boundary_;
    std::string disk_error_;
    std::vector<std::string> not_recorded_;
    std::vector<float> flush_ms_; // one entry per flush (20 per second), never per sample
    bool finished_ = false;
};

} // namespace fovea::sessions

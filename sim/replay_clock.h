// Replayed serial logs decode the same way every time: a pty carries the
// bytes but not their timing, and under load the host's reads coalesce or
// split them differently from the recording, which changes what the ISCAN
// decoder's idle-gap rules see. The replayer registers each device->host
// entry (its size and the time the log says it arrived, on the replay's
// clock) before writing it; the adaptor's stream, wrapped by wrap(), hands
// the bytes back one logged entry per read, stamped with that time. The
// decoder then sees exactly the recorded chunks and times, whatever the
// scheduler did. The replayer also waits, before a logged hang-up and at the
// end, until the host has taken what was written, so no record is lost to
// the reader being late (fovea-sim regress; docs/devices.md).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>

#include "byte_stream.h"

namespace fovea::sim {

class ReplayClock {
public:
    // Replayer side. Call before writing the entry's bytes to the link.
    void wrote(size_t bytes, int64_t due_ns);
    // The line dropped: whatever was not taken is gone; a new link follows.
    void hangup();
    // Waits until the host has taken every registered byte (or stop, or
    // timeout); false on timeout.
    bool wait_taken(const std::atomic<bool>& stop, int64_t timeout_ns);

    // Reader side: the adaptor's stream, re-chunked and re-stamped.
    std::unique_ptr<ByteStream> wrap(std::unique_ptr<ByteStream> inner);

private:
    friend class StampedStream;
    struct Entry {
        uint64_t link;
        size_t size;
        int64_t due;
    };
    std::mutex m_;
    std::condition_variable cv_;
    std::deque<Entry> q_;
    size_t front_taken_ = 0; // bytes of q_.front() already handed out
    uint64_t link_ = 0;      // bumped at each hang-up
};

} // namespace fovea::sim

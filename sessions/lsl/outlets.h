// LSL outlets for chosen Fovea streams (`fovea lsl`): a client process that
// reads the streams from shared memory and pushes every record to an LSL
// outlet, so LabRecorder and any LSL inlet in the lab receive them. The
// metadata is that of the recorder (sessions/channels): stream type, channel
// labels, units and types, nominal rate, a source_id stable across restarts
// (host, runtime folder, stream), the configuration and calibration under
// desc/fovea. Time stamps are the records' CLOCK_MONOTONIC host times, which
// is liblsl's local_clock() on Linux: no conversion, and LSL's time
// correction carries them to other machines.
#pragma once

#include "sessions/channels/stream_meta.h"
#include "sessions/lsl/liblsl.h"

#include "fovea/fovea.hpp"

#include <memory>
#include <string>
#include <vector>

namespace fovea::lsl {

struct OutletOptions {
    std::vector<std::string> streams; // Fovea stream names
    std::string name_prefix = "fovea."; // LSL stream name = prefix + Fovea name
    int max_buffered_s = 60;           // what an outlet keeps for a slow inlet
};

struct OutletStats {
    std::string name;
    std::string source_id;
    uint64_t pushed = 0, lost = 0;
};

class Outlets {
  public:
    // Throws std::runtime_error for an unknown stream (naming the known ones).
    Outlets(Client &client, const LibLsl &lib, OutletOptions opt);
    ~Outlets();
    // Waits up to wait_ms, pushes every new record; false once the daemon is gone.
    bool step(int wait_ms);
    std::vector<OutletStats> stats() const;

  private:
    struct Outlet;
    void push(Outlet &o);
    Client &client_;
    const LibLsl &lib_;
    std::vector<std::unique_ptr<Outlet>> outlets_;
};

} // namespace fovea::lsl

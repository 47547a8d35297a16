// Internal state of a libfovea client (shared memory attachment + control).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "fovea/fovea.h"
#include "layout.h"

struct fovea_client {
    std::string runtime_dir;
    std::string shm_name;       // canonical, or the one RUNTIME/segment names (the canonical one squatted)
    // Set at attach, so that check_restart's look allocates nothing.
    static constexpr size_t kShmNameCap = 64; // canonical + "." + 16 hex digits, with room
    std::string segment_file;   // RUNTIME/segment
    char canonical_shm[kShmNameCap] = {};
    uid_t owner = 0;            // the runtime folder's owner: the one uid trusted for segment and socket
    const uint8_t* base = nullptr;
    size_t size = 0;
    ino_t ino = 0;
    int guard = -1;             // SIGBUS guard slot of the mapping
    fovea::client::Layout layout; // header and descriptors as validated at attach
    int64_t hb_seen = 0;        // last heartbeat value seen, and when it last changed (local clock)
    int64_t hb_changed_ns = 0;
    uint64_t generation = 0;
    uint64_t epoch = 0;         // +1 per attach: readers rebind their cached ring pointers
    int64_t last_check_ns = 0;
    std::mutex ctl_mu;          // control socket: one request at a time
    int ctl_fd = -1;
    std::set<std::string> subscribed; // stream names, redeclared after a daemon restart
    bool redeclare_pending = false; // restart seen, needs not yet redeclared
    fovea_wait_counts* waits = nullptr; // the wait file, when the daemon counts waits (§4.5)

    // The live header: for its atomic words only (state, heartbeat); sizes come from layout.
    const fovea_shm_header* hdr() const { return reinterpret_cast<const fovea_shm_header*>(base); }
    uint32_t stream_total() const { return uint32_t(layout.streams.size()); }
    // Stream id's descriptor as validated (sizes, offsets, name, type).
    const fovea_stream_desc& desc(uint32_t id) const { return layout.streams[id]; }
    // The same descriptor in the mapping: for write_seq, notify, flags, demand only.
    const fovea_stream_desc& live(uint32_t id) const {
        return *reinterpret_cast<const fovea_stream_desc*>(base + layout.offsets[id]);
    }
    // Id of the stream called name, or UINT32_MAX.
    uint32_t find(const char* name) const;
};

namespace fovea::client {

int64_t mono_ns();
int attach(fovea_client* c);           // map the current segment (validates it and its owner)
void detach(fovea_client* c);
// Counted waits (wait_file.cpp): map the daemon's wait file if it offers one.
void map_waits(fovea_client* c);
void unmap_waits(fovea_client* c);
// Where a reader of stream announces its sleeps, or nullptr (it does not).
uint32_t* wait_count(const fovea_client* c, uint32_t stream);
// Reattaches if the daemon was replaced or closed; cheap, rate-limited to one
// check per 200 ms unless force. Returns true if the segment changed.
bool check_restart(fovea_client* c, bool force);
int control_request(fovea_client* c, const std::string& line, std::string& reply);
// Reconnects the control socket and redeclares the client's subscriptions.
void redeclare(fovea_client* c);
// Bytes a reader copies of stream d's records: all of an unknown type's, the
// known prefix of a longer known one; 0 if a known type's is too short.
uint32_t known_size(const fovea_stream_desc& d);
uint32_t known_size(uint32_t record_type, uint32_t record_size);
// FOVEA_ERR_STALE when the daemon's heartbeat has not moved for
// FOVEA_STALE_MS (a stopped or hung daemon), else FOVEA_OK.
int check_stale(fovea_client* c);

} // namespace fovea::client

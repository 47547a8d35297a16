#include "udp_streams.h"

#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "client.h"
#include "error.h"
#include "udp_socket.h"

namespace fovea::client {

namespace {

constexpr int kTries = 3;
constexpr int kRestarts = 3;

// One page: a full-size request from first, its reply's entries appended to
// out. FOVEA_ERR_RESTARTED when the reply's generation is not generation
// (0: the first page, which sets it).
int list_page(int fd, const std::string& where, int try_ms, uint32_t first, uint64_t& generation,
              uint32_t& total, std::vector<fovea_stream_entry>& out) {
    alignas(8) uint8_t m[FOVEA_DGRAM_MAX]{}; // zero padding: the reply may be as long as this
    const fovea_dgram_header h = fovea_dgram_header_make_1_1(FOVEA_DGRAM_STREAMS_REQUEST);
    fovea_streams_body b{};
    b.client_nonce = random_nonce();
    b.first = first;
    std::memcpy(m, &h, sizeof h);
    std::memcpy(m + sizeof h, &b, sizeof b);
    auto ask = [&] {
        return udp_send(fd, m, sizeof m)
                   ? FOVEA_OK
                   : fail(FOVEA_ERR_SYSTEM, "udp streams request to {}: {}", where, std::strerror(errno));
    };
    auto heard = [&](const fovea_dgram_header& rh, const void* body, size_t) -> int {
        if (rh.kind != FOVEA_DGRAM_STREAMS_REPLY && rh.kind != FOVEA_DGRAM_ERROR) return kNotMine; // data, acks
        uint64_t nonce;
        std::memcpy(&nonce, body, sizeof nonce);
        // An ERROR of nonce 0: a daemon that predates §5.3 refusing the kind.
        if (nonce != b.client_nonce && !(rh.kind == FOVEA_DGRAM_ERROR && nonce == 0)) return kNotMine;
        if (rh.kind == FOVEA_DGRAM_ERROR) {
            fovea_ack_body a;
            std::memcpy(&a, body, sizeof a);
            return fail(FOVEA_ERR_DAEMON, "daemon at {} refused the streams request (status {})", where, a.status);
        }
        fovea_streams_body rb;
        std::memcpy(&rb, body, sizeof rb);
        if (generation && rh.generation != generation)
            return fail(FOVEA_ERR_RESTARTED, "daemon at {} restarted while listing streams", where);
        if (rb.first != first)
            return fail(FOVEA_ERR_PROTOCOL, "streams reply from {} starts at {}, asked for {}", where, rb.first, first);
        generation = rh.generation;
        total = rb.total;
        const auto* e = static_cast<const uint8_t*>(body) + sizeof rb;
        for (uint32_t i = 0; i < rb.count; ++i) { // a later minor's longer entries: the known prefix
            fovea_stream_entry entry;
            std::memcpy(&entry, e + size_t(i) * rb.entry_size, sizeof entry);
            entry.name[sizeof entry.name - 1] = 0;
            out.push_back(entry);
        }
        return FOVEA_OK;
    };
    const int r = udp_exchange(fd, kTries, try_ms, ask, heard);
    if (r != FOVEA_ERR_TIMEOUT) return r;
    return fail(FOVEA_ERR_NO_DAEMON, "no answer from a Fovea daemon at {} to a streams request", where);
}

} // namespace

int udp_list_streams(int fd, const std::string& where, int try_ms, UdpStreamList& out) {
    for (int restart = 0; restart < kRestarts; ++restart) {
        out = {};
        uint32_t total = 0;
        int r = FOVEA_OK;
        do {
            const uint32_t first = uint32_t(out.entries.size());
            const size_t before = out.entries.size();
            r = list_page(fd, where, try_ms, first, out.generation, total, out.entries);
            if (r == FOVEA_OK && out.entries.size() == before && first < total)
                return fail(FOVEA_ERR_PROTOCOL, "streams reply from {} holds no entry from id {} of {}", where, first,
                            total);
        } while (r == FOVEA_OK && out.entries.size() < total);
        if (r != FOVEA_ERR_RESTARTED) return r;
    }
    return fail(FOVEA_ERR_RESTARTED, "daemon at {} restarted {} times while listing streams", where, kRestarts);
}

int udp_resolve_names(const UdpStreamList& list, const std::vector<std::string>& names, std::vector<uint32_t>& ids) {
    for (const std::string& name : names) {
        auto it = std::find_if(list.entries.begin(), list.entries.end(),
                               [&](const fovea_stream_entry& e) { return name == e.name; });
        if (it == list.entries.end()) {
            std::string known;
            for (const auto& e : list.entries) known += (known.empty() ? "" : ", ") + std::string(e.name);
            return fail(FOVEA_ERR_ARGUMENT, "no stream named \"{}\" (the daemon has {})", name, known);
        }
        ids.push_back(it->stream_id);
    }
    return FOVEA_OK;
}

uint32_t classic_stream_id(const std::string& name) {
    for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i)
        if (name == fovea_stream_classic_name(i)) return i;
    return UINT32_MAX;
}

} // namespace fovea::client

using namespace fovea::client;

extern "C" int fovea_udp_streams(fovea_udp_query* q, fovea_stream_info* infos, size_t info_size, size_t cap,
                                 size_t* total) {
    if (!q || !total || (cap && !infos)) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    // This is the struct's first version: every caller's is at least as long.
    if (q->size < sizeof(fovea_udp_query))
        return fail(FOVEA_ERR_ARGUMENT, "fovea_udp_query.size {} is too small (set it to sizeof)", q->size);
    if (cap && info_size < sizeof(fovea_stream_info))
        return fail(FOVEA_ERR_ARGUMENT, "info_size {} is too small (pass sizeof(fovea_stream_info))", info_size);
    int fd;
    std::string where;
    int r = udp_connect(q->host, q->port, "udp streams", fd, where);
    if (r != FOVEA_OK) return r;
    UdpStreamList list;
    r = udp_list_streams(fd, where, q->timeout_ms ? int(q->timeout_ms) : 300, list);
    close(fd);
    if (r != FOVEA_OK) return r;
    q->generation = list.generation;
    *total = list.entries.size();
    for (size_t i = 0; i < std::min(cap, list.entries.size()); ++i) {
        const fovea_stream_entry& e = list.entries[i];
        fovea_stream_info out{};
        out.size = sizeof out;
        out.id = e.stream_id;
        out.record_type = e.record_type;
        out.record_size = e.record_size;
        out.known_size = known_size(e.record_type, e.record_size);
        out.active = (e.flags & FOVEA_STREAM_ACTIVE) ? 1 : 0;
        std::memcpy(out.name, e.name, sizeof out.name);
        // A caller built against a newer, longer struct keeps its tail.
        std::memcpy(reinterpret_cast<uint8_t*>(infos) + i * info_size, &out, sizeof out);
    }
    return FOVEA_OK;
}

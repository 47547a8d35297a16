// A producer of protocol "1.7": what a daemon several minors ahead may write,
// built by the evolution rules of docs/protocol.md §8 and nothing else. The C,
// C++ and Python client tests read its segment and datagrams; the values
// every record carries are functions of (stream, seq), so a test knows them.
//
// Segment: header_size 2048 (bytes 1640.. hold fields 1.1 does not know),
// stream descriptors of 128 bytes in the stream table, classic "gaze" records
// of 160 bytes (136 known + 24 new), "gaze@hmd" at id 7 and "seat.state" at
// id 8 with record type 200 (unknown to 1.1).
// Datagrams: minor 7 with 64-byte headers; DATA of "gaze@hmd" with 160-byte
// records, DATA of the unknown type, an ACK with a longer body, a datagram of
// an unknown kind.
#pragma once

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "fovea_names.h"
#include "fovea_protocol.h"
#include "fovea_ring.h"

namespace fovea::future {

constexpr uint32_t kMinor = 7;
constexpr uint32_t kHeaderSize = 2048;
constexpr uint32_t kDescSize = 128;
constexpr uint32_t kLongGaze = 160;       // a gaze record of 1.7
constexpr uint32_t kUnknownType = 200;    // "seat.state" in 1.7
constexpr uint32_t kUnknownSize = 96;
constexpr uint32_t kSlots = 16;
constexpr uint32_t kStreams = 9;
constexpr uint32_t kHmd = 7, kSeat = 8;
constexpr uint64_t kPublished = 5;        // records per stream: seq 0..4
constexpr uint64_t kGeneration = 0x1700000000000017ull;
constexpr uint8_t kTail = 0xab;           // bytes past what 1.1 knows

inline const char* name_of(uint32_t id) {
    static const char* names[kStreams] = {"gaze", "gaze.filtered", "gaze.3d", "head", "events",
                                          "metrics", "status", "gaze@hmd", "seat.state"};
    return names[id];
}

inline uint32_t type_of(uint32_t id) {
    if (id == kHmd) return FOVEA_REC_GAZE;
    if (id == kSeat) return kUnknownType;
    return fovea_stream_record_type(id);
}

inline uint32_t size_of(uint32_t id) {
    if (id == FOVEA_STREAM_GAZE || id == kHmd) return kLongGaze;
    if (id == kSeat) return kUnknownSize;
    return fovea_record_size(type_of(id));
}

// The known x of a gaze record of stream id at seq.
inline float gaze_x(uint32_t id, uint64_t seq) { return float(id) * 0.0625f + float(seq) * 0.125f; }

// Record seq of stream id, size_of(id) bytes: a header, for gaze streams a
// gaze sample whose left x is gaze_x, the rest kTail.
inline std::vector<uint8_t> record(uint32_t id, uint64_t seq) {
    std::vector<uint8_t> r(size_of(id), kTail);
    fovea_record_header h{};
    h.type = uint16_t(type_of(id));
    h.size = uint16_t(size_of(id));
    h.device_id = uint16_t(id + 1);
    h.seq = seq;
    h.t_host_ns = int64_t(1000 + seq);
    h.t_device_ns = FOVEA_TIME_NONE;
    if (type_of(id) == FOVEA_REC_GAZE) {
        fovea_gaze_sample g{};
        g.h = h;
        g.eye[0].x_norm = gaze_x(id, seq);
        g.eye[0].valid = FOVEA_EYE_GAZE;
        g.source_seq = seq + 100;
        std::memcpy(r.data(), &g, sizeof g);
    } else if (fovea_record_size(type_of(id))) {
        std::vector<uint8_t> zero(fovea_record_size(type_of(id)), 0);
        std::memcpy(r.data(), zero.data(), zero.size());
        std::memcpy(r.data(), &h, sizeof h);
    } else {
        std::memcpy(r.data(), &h, sizeof h);
    }
    return r;
}

inline uint32_t slot_size(uint32_t id) { return (8 + size_of(id) + 63) & ~63u; }

// Creates the 1.7 segment of runtime_dir (replacing any), publishes kPublished
// records on every stream, and returns its shm name. The mapping stays until
// unlink_segment.
inline std::string write_segment(const std::string& runtime_dir) {
    char name[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(runtime_dir.c_str(), name);
    const uint64_t table = kHeaderSize;
    uint64_t off = (table + uint64_t(kStreams - FOVEA_STREAM_COUNT) * kDescSize + 63) & ~uint64_t(63);
    uint64_t size = off;
    for (uint32_t i = 0; i < kStreams; ++i) size += uint64_t(slot_size(i)) * kSlots;
    shm_unlink(name);
    int fd = shm_open(name, O_CREAT | O_EXCL | O_RDWR, 0600);
    if (fd < 0 || ftruncate(fd, off_t(size)) != 0) throw std::runtime_error(std::string("shm ") + name);
    void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) throw std::runtime_error("mmap");
    auto* base = static_cast<uint8_t*>(p);
    auto* h = reinterpret_cast<fovea_shm_header*>(base);
    h->version = FOVEA_PROTOCOL_VERSION;
    h->header_size = kHeaderSize;
    h->segment_size = size;
    h->generation = kGeneration;
    h->start_ns = 1;
    h->heartbeat_ns = 1;
    h->state = FOVEA_SHM_STATE_RUNNING;
    h->stream_count = FOVEA_STREAM_COUNT;
    h->daemon_pid = uint32_t(getpid());
    h->minor_version = kMinor;
    h->stream_total = kStreams;
    h->stream_table_offset = table;
    h->stream_desc_size = kDescSize;
    std::memset(base + sizeof(fovea_shm_header), kTail, kHeaderSize - sizeof(fovea_shm_header)); // 1.7's fields
    for (uint32_t i = 0; i < kStreams; ++i) {
        auto* d = i < FOVEA_STREAM_COUNT ? &h->streams[i]
                                         : reinterpret_cast<fovea_stream_desc*>(base + table + (i - FOVEA_STREAM_COUNT) * kDescSize);
        if (i >= FOVEA_STREAM_COUNT) // a 1.7 descriptor: 96 known bytes, then 32 new ones
            std::memset(reinterpret_cast<uint8_t*>(d) + sizeof(fovea_stream_desc), kTail, kDescSize - sizeof(fovea_stream_desc));
        d->stream_id = i;
        d->record_type = type_of(i);
        d->record_size = size_of(i);
        d->slot_size = slot_size(i);
        d->slot_count = kSlots;
        d->flags = FOVEA_STREAM_ACTIVE;
        d->ring_offset = off;
        std::snprintf(d->name, sizeof d->name, "%s", name_of(i));
        off += uint64_t(d->slot_size) * kSlots;
        for (uint64_t seq = 0; seq < kPublished; ++seq) fovea_ring_write(base, d, seq, record(i, seq).data());
    }
    __atomic_store_n(&h->magic, FOVEA_SHM_MAGIC, __ATOMIC_RELEASE);
    munmap(p, size);
    return name;
}

inline void unlink_segment(const std::string& runtime_dir) {
    char name[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(runtime_dir.c_str(), name);
    shm_unlink(name);
}

// ------------------------------------------------------------- datagrams

inline std::vector<uint8_t> dgram(uint8_t kind, uint32_t stream, uint16_t record_size, uint16_t count,
                                  uint8_t header_words) {
    std::vector<uint8_t> b(size_t(header_words) * 8, kTail);
    fovea_dgram_header h{};
    h.magic = FOVEA_DGRAM_MAGIC;
    h.version = FOVEA_PROTOCOL_VERSION;
    h.minor = kMinor;
    h.kind = kind;
    h.header_words = header_words;
    h.stream_id = stream;
    h.record_size = record_size;
    h.count = count;
    h.generation = kGeneration;
    std::memcpy(b.data(), &h, sizeof h);
    return b;
}

// DATA of stream id: count records from first_seq, in a 64-byte header.
inline std::vector<uint8_t> data_dgram(uint32_t id, uint64_t dgram_seq, uint64_t first_seq, uint16_t count) {
    std::vector<uint8_t> b = dgram(FOVEA_DGRAM_DATA, id, uint16_t(size_of(id)), count, 8);
    fovea_dgram_header h;
    std::memcpy(&h, b.data(), sizeof h);
    h.dgram_seq = dgram_seq;
    h.first_seq = first_seq;
    std::memcpy(b.data(), &h, sizeof h);
    fovea_dgram_ext ext{type_of(id), 0};
    std::memcpy(b.data() + sizeof h, &ext, sizeof ext);
    for (uint16_t k = 0; k < count; ++k) {
        auto r = record(id, first_seq + k);
        const size_t at = b.size();
        b.resize(at + r.size());
        std::memcpy(b.data() + at, r.data(), r.size());
    }
    return b;
}

// ACK of nonce: a 48-byte header, the 16 known body bytes, 8 new ones.
inline std::vector<uint8_t> ack_dgram(uint64_t nonce, uint32_t lease_ms) {
    std::vector<uint8_t> b = dgram(FOVEA_DGRAM_ACK, 0, 0, 0, 6);
    const size_t at = b.size();
    b.resize(at + sizeof(fovea_ack_body) + 8, kTail);
    fovea_ack_body a{nonce, lease_ms, FOVEA_DGRAM_OK};
    std::memcpy(b.data() + at, &a, sizeof a);
    return b;
}

// A kind 1.1 does not know (64: far past the kinds taken so far, 1..9).
inline std::vector<uint8_t> unknown_kind_dgram() {
    std::vector<uint8_t> b = dgram(64, 0, 0, 0, 5);
    b.resize(b.size() + 24, kTail);
    return b;
}

} // namespace fovea::future

namespace fovea::future {

// Publishes record seq on stream id of the 1.7 segment of runtime_dir (as its
// writer would), after the kPublished ones.
inline void publish(const std::string& runtime_dir, uint32_t id, uint64_t seq) {
    char name[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(runtime_dir.c_str(), name);
    int fd = shm_open(name, O_RDWR, 0);
    if (fd < 0) throw std::runtime_error(std::string("shm ") + name);
    fovea_shm_header h;
    if (pread(fd, &h, sizeof h, 0) != ssize_t(sizeof h)) throw std::runtime_error("pread");
    void* p = mmap(nullptr, h.segment_size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) throw std::runtime_error("mmap");
    auto* base = static_cast<uint8_t*>(p);
    auto* d = const_cast<fovea_stream_desc*>(fovea_shm_stream(reinterpret_cast<fovea_shm_header*>(base), id));
    fovea_ring_write(base, d, seq, record(id, seq).data());
    munmap(p, h.segment_size);
}

} // namespace fovea::future

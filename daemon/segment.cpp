#include "segment.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "clock.h"
#include "fovea_names.h"
#include "fovea_ring.h"
#include "futex.h"

namespace fovea {

const std::array<StreamSpec, FOVEA_STREAM_COUNT>& stream_specs() {
    // Ring sizes: >= 2 s of the fastest source (2 kHz gaze) so a reader that
    // blinks does not lose data; rare streams get small rings.
    static const std::array<StreamSpec, FOVEA_STREAM_COUNT> specs{{
        {FOVEA_STREAM_GAZE, FOVEA_REC_GAZE, "gaze", 8192},
        {FOVEA_STREAM_GAZE_FILTERED, FOVEA_REC_GAZE_FILTERED, "gaze.filtered", 8192},
        {FOVEA_STREAM_GAZE_3D, FOVEA_REC_GAZE_3D, "gaze.3d", 4096},
        {FOVEA_STREAM_HEAD_POSE, FOVEA_REC_HEAD_POSE, "head", 4096},
        {FOVEA_STREAM_EVENTS, FOVEA_REC_EVENT, "events", 1024},
        {FOVEA_STREAM_METRICS, FOVEA_REC_METRICS, "metrics", 1024},
        {FOVEA_STREAM_DEVICE_STATUS, FOVEA_REC_DEVICE_STATUS, "status", 256},
        {FOVEA_STREAM_GAZE_PREDICTED, FOVEA_REC_GAZE_PREDICTION, "gaze.predicted", 8192},
    }};
    return specs;
}

const StreamSpec* stream_by_name(std::string_view name) {
    for (const auto& s : stream_specs())
        if (name == s.name) return &s;
    return nullptr;
}

namespace {

uint32_t slot_size_for(uint32_t record_size) {
    return (uint32_t(sizeof(fovea_slot_header)) + record_size + 63u) & ~63u;
}

uint64_t new_generation() {
    std::random_device rd;
    uint64_t g = (uint64_t(rd()) << 32) ^ rd() ^ uint64_t(mono_ns());
    return g ? g : 1;
}

} // namespace

Segment::Segment(const std::string& runtime_dir) {
    char name[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(runtime_dir.c_str(), name);
    name_ = name;

    size_t off = (sizeof(fovea_shm_header) + 63) & ~size_t(63);
    size_t total = off;
    for (const auto& s : stream_specs())
        total += size_t(slot_size_for(fovea_record_size(s.type))) * s.slot_count;
    size_ = total;

    shm_unlink(name); // a stale segment from a crashed daemon goes away
    int fd = shm_open(name, O_CREAT | O_EXCL | O_RDWR, 0640);
    if (fd < 0)
        throw std::runtime_error(fmt::format("shm_open({}): {}", name, std::strerror(errno)));
    fchmod(fd, 0640); // owner + group, whatever the umask
    if (ftruncate(fd, off_t(size_)) != 0) {
        int e = errno;
        close(fd);
        shm_unlink(name);
        throw std::runtime_error(fmt::format("ftruncate({}, {}): {}", name, size_, std::strerror(e)));
    }
    void* p = mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, fd, 0);
    close(fd);
    if (p == MAP_FAILED) {
        shm_unlink(name);
        throw std::runtime_error(fmt::format("mmap({}): {}", name, std::strerror(errno)));
    }
    base_ = static_cast<uint8_t*>(p);
    hdr_ = reinterpret_cast<fovea_shm_header*>(base_);

    hdr_->version = FOVEA_PROTOCOL_VERSION;
    hdr_->header_size = sizeof(fovea_shm_header);
    hdr_->segment_size = size_;
    hdr_->generation = new_generation();
    hdr_->start_ns = mono_ns();
    hdr_->heartbeat_ns = hdr_->start_ns;
    hdr_->realtime_offset_ns = realtime_offset_ns();
    hdr_->state = FOVEA_SHM_STATE_STARTING;
    hdr_->stream_count = FOVEA_STREAM_COUNT;
    hdr_->daemon_pid = uint32_t(getpid());
    for (const auto& s : stream_specs()) {
        fovea_stream_desc& d = hdr_->streams[s.id];
        d.stream_id = s.id;
        d.record_type = s.type;
        d.record_size = fovea_record_size(s.type);
        d.slot_size = slot_size_for(d.record_size);
        d.slot_count = s.slot_count;
        d.ring_offset = off;
        std::snprintf(d.name, sizeof d.name, "%s", s.name);
        off += size_t(d.slot_size) * d.slot_count;
    }
    hdr_->streams[FOVEA_STREAM_DEVICE_STATUS].flags = FOVEA_STREAM_ACTIVE; // always produced
    __atomic_store_n(&hdr_->magic, FOVEA_SHM_MAGIC, __ATOMIC_RELEASE); // last: readers trust it
}

void Segment::mark_running() {
    __atomic_store_n(&hdr_->state, FOVEA_SHM_STATE_RUNNING, __ATOMIC_RELEASE);
}

Segment::~Segment() {
    if (!base_) return;
    mark_closed();
    // Only unlink our own object: a newer daemon may have replaced the name.
    char name[FOVEA_SHM_NAME_MAX];
    std::snprintf(name, sizeof name, "%s", name_.c_str());
    int fd = shm_open(name, O_RDONLY, 0);
    if (fd >= 0) {
        fovea_shm_header h;
        if (pread(fd, &h, sizeof h, 0) == ssize_t(sizeof h) && h.generation == hdr_->generation)
            shm_unlink(name);
        close(fd);
    }
    munmap(base_, size_);
}

uint64_t Segment::publish(fovea_stream_id id, void* record) {
    fovea_stream_desc& d = hdr_->streams[id];
    uint64_t seq = __atomic_load_n(&d.write_seq, __ATOMIC_RELAXED);
    static_cast<fovea_record_header*>(record)->seq = seq;
    fovea_ring_write(base_, &d, seq, record);
    __atomic_fetch_add(&hdr_->notify_any, 1u, __ATOMIC_RELEASE);
    futex_wake(&d.notify, kWakeFanout);
    futex_wake(&hdr_->notify_any, kWakeFanout);
    if (watch_mask_.load(std::memory_order_relaxed) & (1u << id)) {
        uint64_t one = 1;
        (void)!write(watch_fd_.load(std::memory_order_relaxed), &one, sizeof one);
    }
    return seq;
}

void Segment::watch(int event_fd, uint32_t mask) {
    watch_fd_.store(event_fd, std::memory_order_relaxed);
    watch_mask_.store(mask, std::memory_order_release);
}

void Segment::heartbeat(int64_t now) {
    __atomic_store_n(&hdr_->heartbeat_ns, now, __ATOMIC_RELEASE);
}

void Segment::mark_closed() {
    __atomic_store_n(&hdr_->state, FOVEA_SHM_STATE_CLOSED, __ATOMIC_RELEASE);
    // Wake every waiter so it notices at once.
    for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i) {
        __atomic_fetch_add(&hdr_->streams[i].notify, 1u, __ATOMIC_RELEASE);
        futex_wake_all(&hdr_->streams[i].notify);
    }
    __atomic_fetch_add(&hdr_->notify_any, 1u, __ATOMIC_RELEASE);
    futex_wake_all(&hdr_->notify_any);
}

} // namespace fovea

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

#include "foundation/clock.h"
#include "fovea_names.h"
#include "fovea_ring.h"
#include "foundation/futex.h"

namespace fovea {

std::vector<StreamSpec> classic_streams() {
    // Ring sizes: >= 2 s of the fastest source (2 kHz gaze) so a reader that
    // blinks does not lose data; rare streams get small rings.
    return {
        {"gaze", FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), 8192},
        {"gaze.filtered", FOVEA_REC_GAZE_FILTERED, sizeof(fovea_gaze_sample), 8192},
        {"gaze.3d", FOVEA_REC_GAZE_3D, sizeof(fovea_gaze3d), 4096},
        {"head", FOVEA_REC_HEAD_POSE, sizeof(fovea_head_pose), 4096},
        {"events", FOVEA_REC_EVENT, sizeof(fovea_event), 1024},
        {"metrics", FOVEA_REC_METRICS, sizeof(fovea_metrics), 1024},
        {"status", FOVEA_REC_DEVICE_STATUS, sizeof(fovea_device_status), 256},
    };
}

bool valid_stream_name(std::string_view n) {
    if (n.empty() || n.size() > 31) return false;
    size_t at = n.find('@');
    std::string_view kind = n.substr(0, at);
    if (kind.empty()) return false;
    for (char c : kind)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.')) return false;
    if (at == std::string_view::npos) return true;
    std::string_view dev = n.substr(at + 1);
    if (dev.empty() || dev.find('@') != std::string_view::npos) return false;
    for (char c : dev)
        if (c <= ' ' || c == 0x7f) return false;
    return true;
}

std::optional<StreamId> Segment::find(std::string_view name) const {
    for (StreamId i = 0; i < specs_.size(); ++i)
        if (specs_[i].name == name) return i;
    return std::nullopt;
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

Segment::Segment(const std::string& runtime_dir, std::vector<StreamSpec> streams) : specs_(std::move(streams)) {
    const auto classic = classic_streams();
    if (specs_.size() < classic.size() || specs_.size() > FOVEA_MAX_STREAMS)
        throw std::runtime_error(fmt::format("segment: {} streams requested; this layout holds the {} classic "
                                             "streams and at most {} in all",
                                             specs_.size(), classic.size(), FOVEA_MAX_STREAMS));
    for (size_t i = 0; i < specs_.size(); ++i) {
        const StreamSpec& s = specs_[i];
        if (i < classic.size() && (s.name != classic[i].name || s.record_type != classic[i].record_type))
            throw std::runtime_error(fmt::format("segment: stream {} must be the classic \"{}\", not \"{}\"", i,
                                                 classic[i].name, s.name));
        if (!valid_stream_name(s.name))
            throw std::runtime_error(fmt::format("segment: bad stream name \"{}\"", s.name));
        if (s.record_size < sizeof(fovea_record_header) || s.record_size > 4096 || s.record_size % 8)
            throw std::runtime_error(fmt::format("segment: stream \"{}\" has a record size of {}", s.name,
                                                 s.record_size));
        if (!s.slot_count || (s.slot_count & (s.slot_count - 1)))
            throw std::runtime_error(fmt::format("segment: stream \"{}\" slot count {} is not a power of two",
                                                 s.name, s.slot_count));
        for (size_t j = 0; j < i; ++j)
            if (specs_[j].name == s.name)
                throw std::runtime_error(fmt::format("segment: stream \"{}\" declared twice", s.name));
    }
    char name[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(runtime_dir.c_str(), name);
    name_ = name;

    size_t off = (sizeof(fovea_shm_header) + 63) & ~size_t(63);
    size_t total = off;
    for (const auto& s : specs_) total += size_t(slot_size_for(s.record_size)) * s.slot_count;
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
    // 1.0 clients read stream_count entries: only the classic ones. The whole
    // table's length is in reserved[0] (core's interim layout, see segment.h).
    hdr_->stream_count = FOVEA_STREAM_COUNT;
    hdr_->reserved[0] = specs_.size();
    hdr_->daemon_pid = uint32_t(getpid());
    for (StreamId id = 0; id < specs_.size(); ++id) {
        const StreamSpec& s = specs_[id];
        fovea_stream_desc& d = hdr_->streams[id];
        d.stream_id = id;
        d.record_type = s.record_type;
        d.record_size = s.record_size;
        d.slot_size = slot_size_for(d.record_size);
        d.slot_count = s.slot_count;
        d.ring_offset = off;
        std::snprintf(d.name, sizeof d.name, "%s", s.name.c_str());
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

uint64_t Segment::publish(StreamId id, void* record) {
    fovea_stream_desc& d = hdr_->streams[id];
    uint64_t seq = __atomic_load_n(&d.write_seq, __ATOMIC_RELAXED);
    auto* h = static_cast<fovea_record_header*>(record);
    h->type = uint16_t(d.record_type);
    h->size = uint16_t(d.record_size);
    h->seq = seq;
    fovea_ring_write(base_, &d, seq, record);
    __atomic_fetch_add(&hdr_->notify_any, 1u, __ATOMIC_RELEASE);
    futex_wake(&d.notify, kWakeFanout);
    futex_wake(&hdr_->notify_any, kWakeFanout);
    if (watched_.load(std::memory_order_relaxed) & (1ull << id)) {
        uint64_t one = 1;
        (void)!write(watch_fd_.load(std::memory_order_relaxed), &one, sizeof one);
    }
    return seq;
}

void Segment::watch(int event_fd) {
    watch_fd_.store(event_fd, std::memory_order_relaxed);
    if (event_fd < 0) watched_.store(0, std::memory_order_release);
}

void Segment::set_watched(StreamId id, bool on) {
    if (on) watched_.fetch_or(1ull << id, std::memory_order_release);
    else watched_.fetch_and(~(1ull << id), std::memory_order_release);
}

void Segment::heartbeat(int64_t now) {
    __atomic_store_n(&hdr_->heartbeat_ns, now, __ATOMIC_RELEASE);
}

void Segment::mark_closed() {
    __atomic_store_n(&hdr_->state, FOVEA_SHM_STATE_CLOSED, __ATOMIC_RELEASE);
    // Wake every waiter so it notices at once.
    for (uint32_t i = 0; i < stream_count(); ++i) {
        __atomic_fetch_add(&hdr_->streams[i].notify, 1u, __ATOMIC_RELEASE);
        futex_wake_all(&hdr_->streams[i].notify);
    }
    __atomic_fetch_add(&hdr_->notify_any, 1u, __ATOMIC_RELEASE);
    futex_wake_all(&hdr_->notify_any);
}

} // namespace fovea

#include "segment.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "foundation/clock.h"
#include "foundation/escape.h"
#include "foundation/futex.h"
#include "fovea_names.h"
#include "fovea_ring.h"
#include "segment_name.h"

namespace fovea {

std::vector<StreamSpec> classic_streams() {
    // Ring sizes: >= 2 s of the fastest source (2 kHz gaze) so a reader that
    // blinks does not lose data; rare streams get small rings. Names and ids
    // are protocol 1.0's (fovea_protocol.h).
    const uint32_t slots[FOVEA_STREAM_COUNT] = {8192, 8192, 4096, 4096, 1024, 1024, 256};
    std::vector<StreamSpec> out;
    for (uint32_t id = 0; id < FOVEA_STREAM_COUNT; ++id) {
        const uint32_t type = fovea_stream_record_type(id);
        out.push_back({fovea_stream_classic_name(id), type, fovea_record_size(type), slots[id]});
    }
    return out;
}

std::string stream_name_error(std::string_view name) {
    if (name.empty()) return "a stream name is empty";
    if (name.size() >= FOVEA_STREAM_NAME_MAX)
        return fmt::format("stream name \"{}\" is {} bytes, at most {}", name, name.size(), FOVEA_STREAM_NAME_MAX - 1);
    size_t at = name.find('@');
    std::string_view kind = name.substr(0, at);
    auto kind_char = [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.'; };
    if (kind.empty()) return fmt::format("stream name \"{}\" has no kind before '@'", name);
    // Name the byte that broke the rule: "Gaze@hmd" and "gaze@HMD" look valid at a glance.
    auto bad = [](char c) { return escape_control(std::string_view(&c, 1)); };
    for (char c : kind)
        if (!kind_char(c))
            return fmt::format("stream name \"{}\": the kind before '@' may hold only a-z 0-9 _ . (not '{}')",
                               escape_control(name), bad(c));
    if (at != std::string_view::npos) {
        std::string_view dev = name.substr(at + 1);
        if (dev.empty()) return fmt::format("stream name \"{}\" has no device after '@'", name);
        for (char c : dev)
            if (!kind_char(c) && c != '-')
                return fmt::format("stream name \"{}\": the device part after '@' may hold only a-z 0-9 _ . - "
                                   "(not '{}')",
                                   escape_control(name), bad(c));
    }
    return {};
}

namespace {

uint32_t slot_size_for(uint32_t record_size) {
    return (uint32_t(sizeof(fovea_slot_header)) + record_size + 63u) & ~63u;
}

size_t align64(size_t n) { return (n + 63) & ~size_t(63); }

uint64_t new_generation() {
    std::random_device rd;
    uint64_t g = (uint64_t(rd()) << 32) ^ rd() ^ uint64_t(mono_ns());
    return g ? g : 1;
}

// The classic seven must come first, unchanged: 1.0 clients find them there.
void check_specs(const std::vector<StreamSpec>& specs) {
    const auto classic = classic_streams();
    if (specs.size() < classic.size())
        throw std::runtime_error(fmt::format("segment: {} streams declared, the {} classic ones must come first",
                                             specs.size(), classic.size()));
    if (specs.size() > 0xffffu) throw std::runtime_error(fmt::format("segment: {} streams is too many", specs.size()));
    std::set<std::string_view> names;
    for (size_t i = 0; i < specs.size(); ++i) {
        const StreamSpec& s = specs[i];
        if (i < classic.size() && (s.name != classic[i].name || s.record_type != classic[i].record_type ||
                                   s.record_size != classic[i].record_size))
            throw std::runtime_error(fmt::format("segment: stream {} is \"{}\", protocol 1.0 puts \"{}\" there", i,
                                                 s.name, classic[i].name));
        if (std::string e = stream_name_error(s.name); !e.empty()) throw std::runtime_error("segment: " + e);
        if (!names.insert(s.name).second)
            throw std::runtime_error(fmt::format("segment: stream \"{}\" declared twice", s.name));
        const uint32_t known = fovea_record_size(s.record_type);
        if (s.record_size < sizeof(fovea_record_header) || s.record_size > 0xffffu || s.record_size % 8 ||
            (known && s.record_size < known))
            throw std::runtime_error(fmt::format("segment: stream \"{}\" has record size {} (type {} needs {}..65535, "
                                                 "a multiple of 8)", s.name, s.record_size, s.record_type,
                                                 known ? known : uint32_t(sizeof(fovea_record_header))));
        if (s.slot_count == 0 || (s.slot_count & (s.slot_count - 1)))
            throw std::runtime_error(fmt::format("segment: stream \"{}\" slot count {} is not a power of two", s.name,
                                                 s.slot_count));
    }
}

} // namespace

Segment::Segment(const std::string& runtime_dir, std::vector<StreamSpec> streams) : specs_(std::move(streams)) {
    check_specs(specs_);
    watched_ = std::make_unique<std::atomic<bool>[]>(specs_.size());
    wake_ = std::make_unique<WakeState[]>(specs_.size());
    lay_out(runtime_dir);
}

// Layout (docs/protocol.md §4.2): header with the classic descriptors inline,
// the stream table of the others (64-byte aligned), then every ring.
void Segment::lay_out(const std::string& runtime_dir) {
    const uint32_t n_inline = FOVEA_STREAM_COUNT;
    const uint32_t n_table = uint32_t(specs_.size()) - n_inline;
    const size_t table_off = align64(sizeof(fovea_shm_header));
    size_t off = align64(table_off + size_t(n_table) * sizeof(fovea_stream_desc));
    size_t total = off;
    for (const auto& s : specs_) total += size_t(slot_size_for(s.record_size)) * s.slot_count;
    size_ = total;

    int fd = create_segment_object(runtime_dir, name_); // the canonical name, or another if it is squatted
    const char* name = name_.c_str();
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
    hdr_->header_size = sizeof(fovea_shm_header); // 1.0 clients demand exactly this
    hdr_->segment_size = size_;
    hdr_->generation = new_generation();
    hdr_->start_ns = mono_ns();
    hdr_->heartbeat_ns = hdr_->start_ns;
    hdr_->realtime_offset_ns = realtime_offset_ns();
    hdr_->state = FOVEA_SHM_STATE_STARTING;
    hdr_->stream_count = n_inline; // what a 1.0 client validates and sees
    hdr_->daemon_pid = uint32_t(getpid());
    hdr_->minor_version = FOVEA_PROTOCOL_MINOR;
    hdr_->stream_total = uint32_t(specs_.size());
    hdr_->stream_table_offset = n_table ? table_off : 0;
    hdr_->stream_desc_size = sizeof(fovea_stream_desc);
    descs_.resize(specs_.size());
    for (uint32_t i = 0; i < specs_.size(); ++i) {
        const StreamSpec& s = specs_[i];
        descs_[i] = i < n_inline ? &hdr_->streams[i]
                                 : reinterpret_cast<fovea_stream_desc*>(base_ + table_off +
                                                                        size_t(i - n_inline) * sizeof(fovea_stream_desc));
        fovea_stream_desc& d = *descs_[i];
        d.stream_id = i;
        d.record_type = s.record_type;
        d.record_size = s.record_size;
        d.slot_size = slot_size_for(s.record_size);
        d.slot_count = s.slot_count;
        d.ring_offset = off;
        std::snprintf(d.name, sizeof d.name, "%s", s.name.c_str());
        off += size_t(d.slot_size) * d.slot_count;
    }
    descs_[FOVEA_STREAM_DEVICE_STATUS]->flags = FOVEA_STREAM_ACTIVE; // always produced
    try {
        waits_ = std::make_unique<WaitFile>(runtime_dir, hdr_->generation);
        hdr_->wait_flags = FOVEA_SHM_WAIT_COUNTED;
    } catch (const std::exception&) {
        shm_unlink(name);
        munmap(base_, size_);
        base_ = nullptr;
        throw;
    }
    __atomic_store_n(&hdr_->magic, FOVEA_SHM_MAGIC, __ATOMIC_RELEASE); // last: readers trust it
}

std::optional<StreamId> Segment::find(std::string_view name) const {
    for (StreamId i = 0; i < specs_.size(); ++i)
        if (specs_[i].name == name) return i;
    return std::nullopt;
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

uint64_t Segment::commit(StreamId id, void* record) {
    fovea_stream_desc& d = *descs_[id];
    auto* h = static_cast<fovea_record_header*>(record);
    uint64_t seq = __atomic_load_n(&d.write_seq, __ATOMIC_RELAXED);
    h->type = uint16_t(d.record_type); // d mirrors specs_[id], one cache line already in use
    h->size = uint16_t(d.record_size);
    h->seq = seq;
    fovea_ring_write(base_, &d, seq, record);
    // Seq_cst, before notify() reads the waiter counts (§4.5's Dekker pair).
    __atomic_fetch_add(&hdr_->notify_any, 1u, __ATOMIC_SEQ_CST);
    return seq;
}

void Segment::notify(StreamId id, int64_t t_host_ns) {
    wake(&descs_[id]->notify, waits_->waited(id), wake_[id], t_host_ns);
    wake(&hdr_->notify_any, waits_->waited_any(), wake_any_, t_host_ns);
    // Seq_cst after commit's seq_cst increment: the watcher's announcement
    // and this record's write_seq pair as the readers' counts do (§4.5). The
    // plain load keeps an awake watcher's line shared, the exchange makes one
    // device thread the one that writes.
    if (watched_[id].load(std::memory_order_relaxed) && watcher_asleep_.load(std::memory_order_seq_cst) &&
        watcher_asleep_.exchange(false, std::memory_order_seq_cst)) {
        uint64_t one = 1;
        (void)!write(watch_fd_.load(std::memory_order_relaxed), &one, sizeof one);
        watch_signals_.fetch_add(1, std::memory_order_relaxed);
    }
}

void Segment::watcher_sleeps() {
    watcher_asleep_.store(true, std::memory_order_seq_cst);
    std::atomic_thread_fence(std::memory_order_seq_cst); // before the watcher looks at write_seq again
}

// The syscall is most of a publish's cost (a FUTEX_WAKE nobody sleeps on
// costs 1-2 µs on this VM, docs/benchmarks.md): make it for announced
// sleepers, and for silent ones at most once per interval of record time
// until one is found; then 1.0's rule (every publish) holds for a while.
void Segment::wake(uint32_t* word, bool waited, WakeState& w, int64_t t_ns) {
    constexpr int64_t kLegacyHoldNs = 10'000'000'000;
    constexpr auto rlx = std::memory_order_relaxed;
    const int64_t last = w.last_ns.load(rlx);
    const bool silent_due =
        t_ns < last || t_ns - last >= unannounced_wake_ns_ || t_ns < w.legacy_until_ns.load(rlx);
    if (!waited && !silent_due) return;
    w.last_ns.store(t_ns, rlx);
    w.calls.fetch_add(1, rlx);
    if (futex_wake(word, kWakeFanout) > 0 && !waited) w.legacy_until_ns.store(t_ns + kLegacyHoldNs, rlx);
}

void Segment::watch(int event_fd) {
    if (event_fd < 0)
        for (StreamId i = 0; i < specs_.size(); ++i) watched_[i].store(false, std::memory_order_relaxed);
    watch_fd_.store(event_fd, std::memory_order_release);
}

void Segment::set_watched(StreamId id, bool on) { watched_[id].store(on, std::memory_order_release); }

void Segment::heartbeat(int64_t now) {
    __atomic_store_n(&hdr_->heartbeat_ns, now, __ATOMIC_RELEASE);
}

void Segment::mark_closed() {
    __atomic_store_n(&hdr_->state, FOVEA_SHM_STATE_CLOSED, __ATOMIC_RELEASE);
    // Wake every waiter so it notices at once.
    for (fovea_stream_desc* d : descs_) {
        __atomic_fetch_add(&d->notify, 1u, __ATOMIC_RELEASE);
        futex_wake_all(&d->notify);
    }
    __atomic_fetch_add(&hdr_->notify_any, 1u, __ATOMIC_RELEASE);
    futex_wake_all(&hdr_->notify_any);
}

} // namespace fovea

// Stream readers over the shared-memory rings: latest, read-new with loss
// count, and futex or spin waits. Never writes to the segment.
#include <cstring>
#include <new>

#include "client.h"
#include "error.h"
#include "fovea_os.h"
#include "fovea_ring.h"

using namespace fovea::client;

struct fovea_reader {
    fovea_client* c;
    uint32_t stream;
    uint64_t generation;
    uint64_t cursor;        // next seq to deliver
    bool pass_wake = false; // woken by a publish: wake two more readers once the record is taken
};

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ volatile("yield");
#endif
}

const fovea_stream_desc& desc(const fovea_reader* r) { return r->c->hdr()->streams[r->stream]; }

// Follows a daemon restart: the new daemon's records start again at seq 0.
void follow(fovea_reader* r) {
    check_restart(r->c, false);
    if (r->generation != r->c->generation) {
        r->generation = r->c->generation;
        r->cursor = 0;
    }
}

// Protocol §4.5: a woken reader wakes two more. Done after this reader has
// copied its record, so the syscall is not on its own path to the data.
void pass_wake_on(fovea_reader* r) {
    if (!r->pass_wake) return;
    r->pass_wake = false;
    fovea_futex_wake(&desc(r).notify, 2);
}

} // namespace

extern "C" {

int fovea_reader_open(fovea_client* c, uint32_t stream, fovea_reader** out) {
    if (!c || !out) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (stream >= c->hdr()->stream_count) return fail(FOVEA_ERR_ARGUMENT, "no stream {}", stream);
    auto* r = new (std::nothrow) fovea_reader{c, stream, c->generation, 0};
    if (!r) return fail(FOVEA_ERR_SYSTEM, "out of memory");
    r->cursor = fovea_ring_write_seq(&desc(r));
    *out = r;
    return FOVEA_OK;
}

void fovea_reader_close(fovea_reader* r) {
    if (r) pass_wake_on(r);
    delete r;
}

size_t fovea_reader_record_size(const fovea_reader* r) { return r ? desc(r).record_size : 0; }

int fovea_latest(fovea_reader* r, void* record, size_t cap) {
    if (!r || !record) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    follow(r);
    const fovea_stream_desc& d = desc(r);
    if (cap < d.record_size) return fail(FOVEA_ERR_ARGUMENT, "buffer {} < record size {}", cap, d.record_size);
    for (int tries = 0; tries < 16; ++tries) {
        uint64_t end = fovea_ring_write_seq(&d);
        if (end == 0) return fail(FOVEA_ERR_NO_DATA, "stream {} has no record yet", d.name);
        if (fovea_ring_read(r->c->base, &d, end - 1, record) == FOVEA_RING_OK) {
            r->cursor = end;
            pass_wake_on(r);
            return FOVEA_OK;
        }
    }
    return fail(FOVEA_ERR_NO_DATA, "stream {}: writer kept overtaking the read", d.name);
}

int fovea_read_new(fovea_reader* r, void* records, size_t cap, size_t* n, uint64_t* lost) {
    if (!r || (!records && cap) || !n) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *n = 0;
    follow(r);
    const fovea_stream_desc& d = desc(r);
    const size_t max = cap / d.record_size;
    uint64_t lost_here = 0;
    uint64_t end = fovea_ring_write_seq(&d);
    if (end - r->cursor > d.slot_count) { // fell behind by more than a ring
        lost_here += end - r->cursor - d.slot_count;
        r->cursor = end - d.slot_count;
    }
    auto* out = static_cast<uint8_t*>(records);
    while (r->cursor < end && *n < max) {
        fovea_ring_status st = fovea_ring_read(r->c->base, &d, r->cursor, out + *n * d.record_size);
        if (st == FOVEA_RING_NOT_YET) break;
        if (st == FOVEA_RING_OK) ++*n;
        else ++lost_here;
        ++r->cursor;
    }
    if (lost) *lost += lost_here;
    pass_wake_on(r);
    return FOVEA_OK;
}

int fovea_wait(fovea_reader* r, int timeout_ms) {
    if (!r) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    const int64_t deadline = timeout_ms < 0 ? INT64_MAX : mono_ns() + int64_t(timeout_ms) * 1'000'000;
    pass_wake_on(r); // never sleep on a wake-up still owed to others
    for (;;) {
        follow(r);
        const fovea_stream_desc& d = desc(r);
        uint32_t seen = __atomic_load_n(&d.notify, __ATOMIC_ACQUIRE);
        if (fovea_ring_write_seq(&d) > r->cursor) return FOVEA_OK;
        int64_t now = mono_ns();
        if (now >= deadline) return fail(FOVEA_ERR_TIMEOUT, "no record on {} within {} ms", d.name, timeout_ms);
        // Sleep at most 200 ms at a time so a daemon that died without waking
        // us (SIGKILL) is noticed and followed.
        fovea_futex_wait(&d.notify, seen, std::min<int64_t>(deadline - now, 200'000'000));
        if (fovea_ring_write_seq(&d) > r->cursor) {
            r->pass_wake = true; // passed on once the caller has taken the record (or waits again)
            return FOVEA_OK;
        }
    }
}

int fovea_wait_spin(fovea_reader* r, int timeout_ms) {
    if (!r) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    const int64_t deadline = timeout_ms < 0 ? INT64_MAX : mono_ns() + int64_t(timeout_ms) * 1'000'000;
    for (;;) {
        follow(r);
        const fovea_stream_desc* d = &desc(r);
        for (int i = 0; i < 4096; ++i) {
            if (fovea_ring_write_seq(d) > r->cursor) return FOVEA_OK;
            cpu_relax();
        }
        if (mono_ns() >= deadline) return fail(FOVEA_ERR_TIMEOUT, "no record on {} within {} ms", d->name, timeout_ms);
    }
}

} // extern "C"

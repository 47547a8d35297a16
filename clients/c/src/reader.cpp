// Stream readers over the shared-memory rings: latest, read-new with loss
// count, and futex, spin or paced waits. Never writes to the segment; the
// wait file's counts are the only shared memory it writes.
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <new>
#include <string>

#include "client.h"
#include "error.h"
#include "fovea_os.h"
#include "fovea_pacing.h"
#include "fovea_ring.h"

using namespace fovea::client;

// A reader caches its stream's ring geometry, validated once when it binds
// (fovea_check_header at attach), so that the per-record path reads only the
// slot's lock and record from shared memory, never the descriptor's sizes.
struct fovea_reader {
    fovea_client* c;
    std::string name;       // followed across daemon restarts (ids may change)
    uint32_t stream = 0;
    uint64_t epoch = 0;     // client attach this binding belongs to
    uint64_t generation = 0;
    bool bound = false;     // false: the stream is gone (a restarted daemon lacks it)
    const uint8_t* slots = nullptr;
    uint64_t mask = 0;
    uint32_t slot_size = 0;
    uint32_t copy_size = 0; // min(record_size, what this library knows)
    const fovea_stream_desc* d = nullptr; // for write_seq and notify only
    uint32_t* waiting = nullptr; // this stream's count in the wait file, or nullptr (§4.5)
    uint64_t cursor = 0;    // next seq to deliver
    bool pass_wake = false; // woken by a publish: wake two more readers once the record is taken
    fovea_pacing pace{};    // fovea_wait_paced's estimate of the stream's clock
    fovea_wait_stats paced{}; // and what its calls did
};

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ volatile("yield");
#endif
}

// Binds r to stream id of the client's current mapping.
int bind(fovea_reader* r, uint32_t id) {
    const fovea_client* c = r->c;
    r->epoch = c->epoch;
    r->bound = false;
    if (id >= c->stream_total()) return fail(FOVEA_ERR_ARGUMENT, "no stream {} (the daemon has {})", id, c->stream_total());
    const fovea_stream_desc& d = c->desc(id);
    const uint32_t copy = known_size(d);
    if (!copy)
        return fail(FOVEA_ERR_PROTOCOL, "stream {} (\"{:.32s}\") has {}-byte records of type {}, shorter than this "
                    "library's {}", id, d.name, d.record_size, d.record_type, fovea_record_size(d.record_type));
    r->stream = id;
    r->name.assign(d.name, strnlen(d.name, FOVEA_STREAM_NAME_MAX));
    r->d = &c->live(id); // its atomics only: the sizes below come from the validated copy
    r->slots = c->base + d.ring_offset;
    r->mask = uint64_t(d.slot_count) - 1;
    r->slot_size = d.slot_size;
    r->copy_size = copy;
    r->waiting = wait_count(c, id);
    r->bound = true;
    return FOVEA_OK;
}

inline const fovea_slot_header* slot(const fovea_reader* r, uint64_t seq) {
    return reinterpret_cast<const fovea_slot_header*>(r->slots + (seq & r->mask) * r->slot_size);
}

// Follows a daemon restart: the new daemon's records start again at seq 0,
// and the stream is found again by name.
int follow(fovea_reader* r) {
    check_restart(r->c, false);
    if (r->epoch != r->c->epoch) {
        r->pass_wake = false; // the old mapping's waiters are not ours to wake
        uint32_t id = r->c->find(r->name.c_str());
        int res = id == UINT32_MAX ? fail(FOVEA_ERR_NO_DATA, "stream \"{}\" is gone (the daemon restarted without it)",
                                         r->name)
                                   : bind(r, id);
        if (r->generation != r->c->generation) {
            r->generation = r->c->generation;
            r->cursor = 0;
        }
        if (res != FOVEA_OK) return res;
    }
    if (!r->bound) {
        uint32_t id = r->c->find(r->name.c_str());
        if (id == UINT32_MAX) return fail(FOVEA_ERR_NO_DATA, "stream \"{}\" is gone (the daemon restarted without it)", r->name);
        return bind(r, id);
    }
    return FOVEA_OK;
}

// Protocol §4.5: a woken reader wakes two more. Done after this reader has
// copied its record, so the syscall is not on its own path to the data.
void pass_wake_on(fovea_reader* r) {
    if (!r->pass_wake) return;
    r->pass_wake = false;
    if (!r->waiting || fovea_wait_others(r->waiting)) fovea_futex_wake(&r->d->notify, 2);
}

// Sleeps on the stream's notify word until a publish after seen or the
// timeout. Announced in the wait file, so the daemon knows to wake us: the
// announcement comes before the last look at write_seq (fovea_ring.h).
void sleep_on(fovea_reader* r, uint32_t seen, int64_t timeout_ns) {
    const fovea_stream_desc& d = *r->d;
    if (r->waiting) {
        fovea_wait_announce(r->waiting);
        seen = __atomic_load_n(&d.notify, __ATOMIC_SEQ_CST);
        if (fovea_ring_write_seq(&d) <= r->cursor) fovea_futex_wait(&d.notify, seen, timeout_ns);
        fovea_wait_withdraw(r->waiting);
        return;
    }
    fovea_futex_wait(&d.notify, seen, timeout_ns);
}

// Paced waits: the newest record's seq and host time, from its slot (and
// the one before it while the rate is unknown, to learn it at once).
void learn_rate(fovea_reader* r) {
    const uint64_t end = fovea_ring_write_seq(r->d);
    fovea_record_header h;
    for (uint64_t seq = end >= 2 && !fovea_pacing_known(&r->pace) ? end - 2 : end - 1; seq < end; ++seq)
        if (fovea_ring_read_slot(slot(r, seq), seq, &h, sizeof h) == FOVEA_RING_OK) fovea_pacing_saw(&r->pace, seq, h.t_host_ns);
}

// Busy-polls write_seq until it passes the cursor (true) or until the time until.
bool poll_until(const fovea_reader* r, int64_t until) {
    for (;;) {
        for (int i = 0; i < 64; ++i) {
            if (fovea_ring_write_seq(r->d) > r->cursor) return true;
            cpu_relax();
        }
        if (mono_ns() >= until) return false;
    }
}

// A timer sleep: nobody has to wake us, so the daemon's publish makes no
// syscall. A paced waiter's thread gets precise timers, once.
void sleep_until(int64_t t_ns) {
    static thread_local bool precise = false;
    if (!precise) {
        fovea_precise_timers();
        precise = true;
    }
    fovea_sleep_until_ns(t_ns);
}

// A paced wait ended with a record there: how it ended, counted.
int count_wait(fovea_reader* r, uint64_t fovea_wait_stats::*counter) {
    ++(r->paced.*counter);
    ++r->paced.waits;
    return FOVEA_OK;
}

// The same for a record that came during the wait: its stamp is learnt first.
int paced_ok(fovea_reader* r, uint64_t fovea_wait_stats::*counter) {
    learn_rate(r);
    return count_wait(r, counter);
}

int ms_left(int64_t deadline) {
    if (deadline == INT64_MAX) return -1;
    const int64_t left = deadline - mono_ns();
    return left <= 0 ? 0 : int((left + 999'999) / 1'000'000);
}

} // namespace

extern "C" {

int fovea_reader_open(fovea_client* c, uint32_t stream, fovea_reader** out) {
    if (!c || !out) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *out = nullptr;
    auto* r = new (std::nothrow) fovea_reader{};
    if (!r) return fail(FOVEA_ERR_SYSTEM, "out of memory");
    r->c = c;
    r->generation = c->generation;
    if (int res = bind(r, stream); res != FOVEA_OK) {
        delete r;
        return res;
    }
    r->cursor = fovea_ring_write_seq(r->d);
    *out = r;
    return FOVEA_OK;
}

void fovea_reader_close(fovea_reader* r) {
    if (r && r->bound && r->epoch == r->c->epoch) pass_wake_on(r);
    delete r;
}

size_t fovea_reader_record_size(const fovea_reader* r) { return r ? r->copy_size : 0; }

int fovea_latest(fovea_reader* r, void* record, size_t cap) {
    if (!r || !record) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (int res = follow(r); res != FOVEA_OK) return res;
    if (cap < r->copy_size) return fail(FOVEA_ERR_ARGUMENT, "buffer {} < record size {}", cap, r->copy_size);
    for (int tries = 0; tries < 16; ++tries) {
        uint64_t end = fovea_ring_write_seq(r->d);
        if (end == 0) return fail(FOVEA_ERR_NO_DATA, "stream {} has no record yet", r->name);
        if (fovea_ring_read_slot(slot(r, end - 1), end - 1, record, r->copy_size) == FOVEA_RING_OK) {
            r->cursor = end;
            pass_wake_on(r);
            return FOVEA_OK;
        }
    }
    return fail(FOVEA_ERR_NO_DATA, "stream {}: writer kept overtaking the read", r->name);
}

int fovea_read_new(fovea_reader* r, void* records, size_t cap, size_t* n, uint64_t* lost) {
    if (!r || (!records && cap) || !n) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    *n = 0;
    if (int res = follow(r); res != FOVEA_OK) return res;
    const size_t size = r->copy_size;
    const size_t max = cap / size;
    const uint64_t ring = r->mask + 1;
    uint64_t lost_here = 0;
    uint64_t end = fovea_ring_write_seq(r->d);
    if (end - r->cursor > ring) { // fell behind by more than a ring
        lost_here += end - r->cursor - ring;
        r->cursor = end - ring;
    }
    auto* out = static_cast<uint8_t*>(records);
    while (r->cursor < end && *n < max) {
        fovea_ring_status st = fovea_ring_read_slot(slot(r, r->cursor), r->cursor, out + *n * size, size);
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
    if (r->bound && r->epoch == r->c->epoch) pass_wake_on(r); // never sleep on a wake-up owed to others
    for (;;) {
        int res = follow(r);
        int64_t now = mono_ns();
        if (res != FOVEA_OK) { // the stream is gone: wait for a daemon that has it again
            if (now >= deadline) return res;
            struct timespec ts = {0, 50'000'000};
            nanosleep(&ts, nullptr);
            continue;
        }
        const fovea_stream_desc& d = *r->d;
        uint32_t seen = __atomic_load_n(&d.notify, __ATOMIC_ACQUIRE);
        if (fovea_ring_write_seq(&d) > r->cursor) return FOVEA_OK;
        if (now >= deadline) return fail(FOVEA_ERR_TIMEOUT, "no record on {} within {} ms", r->name, timeout_ms);
        if (int stale = check_stale(r->c); stale != FOVEA_OK) return stale;
        // Sleep at most 200 ms at a time so a daemon that died without waking
        // us (SIGKILL) is noticed and followed.
        sleep_on(r, seen, std::min<int64_t>(deadline - now, 200'000'000));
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
        int res = follow(r);
        if (res == FOVEA_OK) {
            const fovea_stream_desc* d = r->d;
            for (int i = 0; i < 4096; ++i) {
                if (fovea_ring_write_seq(d) > r->cursor) return FOVEA_OK;
                cpu_relax();
            }
            if (int stale = check_stale(r->c); stale != FOVEA_OK) return stale;
        }
        if (mono_ns() >= deadline)
            return res != FOVEA_OK ? res : fail(FOVEA_ERR_TIMEOUT, "no record on {} within {} ms", r->name, timeout_ms);
    }
}

int fovea_wait_paced(fovea_reader* r, int timeout_ms) {
    if (!r) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    const int64_t deadline = timeout_ms < 0 ? INT64_MAX : mono_ns() + int64_t(timeout_ms) * 1'000'000;
    if (r->bound && r->epoch == r->c->epoch) pass_wake_on(r);
    if (follow(r) == FOVEA_OK) {
        learn_rate(r);
        if (fovea_ring_write_seq(r->d) > r->cursor) return count_wait(r, &fovea_wait_stats::ready); // just learnt
        fovea_pacing* p = &r->pace;
        if (fovea_pacing_known(p) && !fovea_pacing_worth_polling(p)) fovea_pacing_unpolled(p); // too uneven: the futex
        else if (fovea_pacing_known(p) && mono_ns() < fovea_pacing_give_up(p)) { // a record is due soon (not a pause)
            if (const int64_t wake = std::min(fovea_pacing_wake(p), deadline); wake > mono_ns()) {
                sleep_until(wake);
                if (fovea_ring_write_seq(r->d) > r->cursor) {
                    if (wake < deadline) fovea_pacing_overslept(p);
                    return paced_ok(r, &fovea_wait_stats::overslept);
                }
            }
            const int64_t t0 = mono_ns();
            const bool got = poll_until(r, std::min(fovea_pacing_give_up(p), deadline));
            r->paced.poll_ns += uint64_t(mono_ns() - t0);
            if (got) {
                fovea_pacing_caught(p);
                return paced_ok(r, &fovea_wait_stats::caught);
            }
            if (mono_ns() >= deadline) return fail(FOVEA_ERR_TIMEOUT, "no record on {} within {} ms", r->name, timeout_ms);
        }
    }
    // Rate unknown, a pause, a late record, or the stream gone: fovea_wait's rules.
    const int res = fovea_wait(r, ms_left(deadline));
    return res == FOVEA_OK ? paced_ok(r, &fovea_wait_stats::futex) : res;
}

int fovea_wait_paced_stats(const fovea_reader* r, fovea_wait_stats* st) {
    if (!r || !st) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (st->size < offsetof(fovea_wait_stats, waits) + sizeof st->waits)
        return fail(FOVEA_ERR_ARGUMENT, "fovea_wait_stats.size {} is too small (set it to sizeof)", st->size);
    fovea_wait_stats v = r->paced;
    v.size = std::min<uint32_t>(st->size, sizeof v);
    v.period_ns = r->pace.period_ns;
    v.margin_ns = r->pace.margin_ns;
    std::memcpy(st, &v, v.size);
    return FOVEA_OK;
}

} // extern "C"

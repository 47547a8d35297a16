/*
 * Reference implementation of the shared-memory ring of protocol 1: the
 * seqlock write and read of one slot. Plain C with GCC/Clang __atomic
 * builtins (C and C++ alike), no other dependencies. The daemon writes with
 * fovea_ring_write; libfovea and in-process readers read with
 * fovea_ring_read. docs/protocol.md states the same algorithm in words.
 */
#ifndef FOVEA_RING_H
#define FOVEA_RING_H

#include <string.h>

#include "fovea_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fovea_ring_status {
    FOVEA_RING_OK = 0,         /* record copied */
    FOVEA_RING_NOT_YET = 1,    /* record seq not published yet */
    FOVEA_RING_OVERWRITTEN = 2 /* slot reused by a newer record: seq lost */
} fovea_ring_status;

static inline fovea_slot_header *fovea_ring_slot(uint8_t *base, const fovea_stream_desc *d,
                                                 uint64_t seq)
{
    return (fovea_slot_header *)(base + d->ring_offset +
                                 (seq & (uint64_t)(d->slot_count - 1)) * d->slot_size);
}

/* Number of records published so far (= seq of the next record). */
static inline uint64_t fovea_ring_write_seq(const fovea_stream_desc *d)
{
    return __atomic_load_n(&d->write_seq, __ATOMIC_ACQUIRE);
}

/* The seqlock write of record seq (size bytes) into its slot: lock 2*seq+1,
 * the bytes, lock 2*seq+2. One writer per slot. */
static inline void fovea_ring_write_slot(fovea_slot_header *slot, uint64_t seq, const void *record, size_t size)
{
    __atomic_store_n(&slot->lock, 2 * seq + 1, __ATOMIC_RELAXED);
    __atomic_thread_fence(__ATOMIC_RELEASE);
    memcpy(slot + 1, record, size);
    __atomic_store_n(&slot->lock, 2 * seq + 2, __ATOMIC_RELEASE);
}

/* Single writer per stream. The record's header.seq must already be seq.
 * The notify increment is sequentially consistent: with counted waits
 * (§4.5) the writer then reads the stream's waiter count, and a reader adds
 * itself to that count before it reads notify, so either the writer sees the
 * reader or the reader sees the record (Dekker). */
static inline void fovea_ring_write(uint8_t *base, fovea_stream_desc *d, uint64_t seq,
                                    const void *record)
{
    fovea_ring_write_slot(fovea_ring_slot(base, d, seq), seq, record, d->record_size);
    __atomic_store_n(&d->write_seq, seq + 1, __ATOMIC_RELEASE);
    __atomic_fetch_add(&d->notify, 1u, __ATOMIC_SEQ_CST);
}

/* Counted waits, the reader's half: announce before the last check of
 * write_seq and the FUTEX_WAIT, withdraw after waking. count is
 * fovea_wait_counts.waiters[id] (or .any) in the reader's writable mapping
 * of the wait file. */
static inline void fovea_wait_announce(uint32_t *count) { __atomic_fetch_add(count, 1u, __ATOMIC_SEQ_CST); }
static inline void fovea_wait_withdraw(uint32_t *count) { __atomic_fetch_sub(count, 1u, __ATOMIC_SEQ_CST); }
/* Whether a woken reader should pass the wake on: someone else still sleeps. */
static inline int fovea_wait_others(const uint32_t *count) { return __atomic_load_n(count, __ATOMIC_SEQ_CST) != 0; }

/* The seqlock read: copies the first size bytes of record seq from its slot
 * into out. size is the reader's own, validated once against the stream
 * (at most record_size; a reader that knows a shorter record copies its known
 * prefix), never re-read from the shared segment. Never blocks: retries only
 * while the writer is inside this very slot, which takes nanoseconds. */
static inline fovea_ring_status fovea_ring_read_slot(const fovea_slot_header *slot, uint64_t seq,
                                                     void *out, size_t size)
{
    const uint64_t want = 2 * seq + 2;
    for (int tries = 0; tries < 1000; ++tries) {
        uint64_t l1 = __atomic_load_n(&slot->lock, __ATOMIC_ACQUIRE);
        if (l1 == want - 1) continue; /* being written right now */
        if (l1 < want) return FOVEA_RING_NOT_YET;
        if (l1 > want) return FOVEA_RING_OVERWRITTEN;
        memcpy(out, slot + 1, size);
        __atomic_thread_fence(__ATOMIC_ACQUIRE);
        uint64_t l2 = __atomic_load_n(&slot->lock, __ATOMIC_RELAXED);
        if (l2 == l1) return FOVEA_RING_OK;
        return FOVEA_RING_OVERWRITTEN; /* lapped while copying */
    }
    return FOVEA_RING_NOT_YET; /* writer preempted mid-slot; caller retries later */
}

/* fovea_ring_read_slot at record seq's slot of stream d (for in-process
 * readers, which trust the descriptor: the daemon wrote it). */
static inline fovea_ring_status fovea_ring_read(const uint8_t *base, const fovea_stream_desc *d,
                                                uint64_t seq, void *out, size_t size)
{
    return fovea_ring_read_slot(fovea_ring_slot((uint8_t *)base, d, seq), seq, out, size);
}

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_RING_H */

/*
 * The paced wait's arithmetic (docs/protocol.md §4.5, "Paced"): from a
 * stream's record times, when its next record is due and how early a reader
 * should stop sleeping for it. Plain C, no clock and no system calls, so the
 * same rules serve libfovea's fovea_wait_paced and any other reader (the
 * Python client mirrors them), and are tested with made-up times.
 *
 * Devices are clocked: record k comes at about t0 + k * period, each one late
 * by its own jitter. Predicting from the last record's stamp would carry that
 * record's lateness into the next due time, so rate and phase are tracked:
 * the first FOVEA_PACING_AVERAGE_STEPS steps give the period as a plain
 * average; after that an alpha-beta filter follows the phase (1/8 of each
 * error) and the period (1/64), and one late record barely moves either.
 * A record more than half a period off its slot moves neither: after a host
 * stall the device's backlog arrives in a burst, and taking its first record
 * as an error of 50 ms would grow a 0.5 ms period by 0.8 ms (the reader then
 * slept through records for hundreds of periods). FOVEA_PACING_RELEARN_AFTER
 * such records in a row are a new clock (a new rate, or records lost for
 * good): the rate is learnt again.
 * The margin starts at period/8 (at most FOVEA_PACING_MAX_POLL_NS) and stays
 * in [20 µs, period/2]: doubled when the timer woke after the record was in,
 * shrunk by 1/64 when the record came during the poll. (Doubling and shrinking settle where about 1 wait in 45
 * oversleeps, ln 2 = 44 ln(64/63); with 1/16 it was 1 in 12, and each
 * oversleep costs that record some latency.)
 * A margin past FOVEA_PACING_MAX_POLL_NS means the records come too unevenly
 * for polling to pay (a jittery link, or cores shared with the device's own
 * threads, which the poller then delays): the reader waits on the futex, and
 * each such wait shrinks the margin as a catch does, so polling is tried
 * again now and then.
 */
#ifndef FOVEA_PACING_H
#define FOVEA_PACING_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FOVEA_PACING_MIN_MARGIN_NS 20000     /* below this a timer wake-up is never on time */
#define FOVEA_PACING_MAX_GAP_NS 1000000000   /* a longer gap is a pause, not the rate */
#define FOVEA_PACING_AVERAGE_STEPS 16
#define FOVEA_PACING_RELEARN_AFTER 16        /* records off their slots in a row */
#define FOVEA_PACING_MAX_POLL_NS 200000      /* a margin past this costs more than a futex wake */

typedef struct fovea_pacing {
    int have;             /* a record was seen */
    uint64_t seq, first_seq;
    int64_t t, first_t;   /* t: where record seq belongs on the device's clock */
    int64_t period_ns;    /* 0 = not known yet */
    int64_t margin_ns;
    uint32_t off_slot;    /* records more than half a period off their slots, in a row */
} fovea_pacing;           /* zero-initialise */

static inline int64_t fovea_pacing_clamp(const fovea_pacing *p, int64_t m)
{
    const int64_t hi = p->period_ns / 2 > FOVEA_PACING_MIN_MARGIN_NS ? p->period_ns / 2 : FOVEA_PACING_MIN_MARGIN_NS;
    return m < FOVEA_PACING_MIN_MARGIN_NS ? FOVEA_PACING_MIN_MARGIN_NS : m > hi ? hi : m;
}

/* The phase starts over at (seq, t); a known period is kept. */
static inline void fovea_pacing_start(fovea_pacing *p, uint64_t seq, int64_t t_ns)
{
    p->have = 1;
    p->seq = p->first_seq = seq;
    p->t = p->first_t = t_ns;
    p->off_slot = 0; /* "in a row" counts on one phase only */
    if (p->period_ns <= 0) p->period_ns = p->margin_ns = 0;
}

/* The newest record is seq, stamped t_ns (its t_host_ns). A restart (seq
 * going back), time going back or a pause longer than FOVEA_PACING_MAX_GAP_NS
 * starts the phase over. */
static inline void fovea_pacing_saw(fovea_pacing *p, uint64_t seq, int64_t t_ns)
{
    if (p->have && seq == p->seq) return;
    if (!p->have || seq < p->seq || t_ns <= p->t || t_ns - p->t > FOVEA_PACING_MAX_GAP_NS) {
        fovea_pacing_start(p, seq, t_ns);
        return;
    }
    if (seq - p->first_seq <= FOVEA_PACING_AVERAGE_STEPS) { /* learning: the average step so far */
        p->period_ns = (t_ns - p->first_t) / (int64_t)(seq - p->first_seq);
        if (!p->margin_ns) /* period/8, but a slow stream starts where polling still pays */
            p->margin_ns = fovea_pacing_clamp(p, p->period_ns / 8 < FOVEA_PACING_MAX_POLL_NS ? p->period_ns / 8
                                                                                             : FOVEA_PACING_MAX_POLL_NS);
        p->seq = seq;
        p->t = t_ns;
        return;
    }
    const int64_t n = (int64_t)(seq - p->seq);
    const int64_t err = t_ns - (p->t + n * p->period_ns);
    if (err > p->period_ns / 2 || err < -p->period_ns / 2) { /* not evidence about the clock */
        if (++p->off_slot >= FOVEA_PACING_RELEARN_AFTER) {
            p->period_ns = 0;
            fovea_pacing_start(p, seq, t_ns);
            return;
        }
        p->t += n * p->period_ns;
        p->seq = seq;
        return;
    }
    p->off_slot = 0;
    p->t += n * p->period_ns + err / 8;
    p->period_ns += err / (64 * n);
    if (p->period_ns <= 0) { /* a nonsense rate: learn it again */
        fovea_pacing_start(p, seq, t_ns);
        return;
    }
    p->seq = seq;
    p->margin_ns = fovea_pacing_clamp(p, p->margin_ns);
}

static inline int fovea_pacing_known(const fovea_pacing *p) { return p->period_ns > 0; }
/* When the record after the newest seen is due; when to stop sleeping for it;
 * until when it is still worth polling (past that, sleep on the futex). */
static inline int64_t fovea_pacing_due(const fovea_pacing *p) { return p->t + p->period_ns; }
static inline int64_t fovea_pacing_wake(const fovea_pacing *p) { return fovea_pacing_due(p) - p->margin_ns; }
static inline int64_t fovea_pacing_give_up(const fovea_pacing *p)
{
    return fovea_pacing_due(p) + (p->margin_ns > p->period_ns / 4 ? p->margin_ns : p->period_ns / 4);
}
/* The timer woke after the record was in: wake earlier next time. */
static inline void fovea_pacing_overslept(fovea_pacing *p) { p->margin_ns = fovea_pacing_clamp(p, p->margin_ns * 2); }
/* The record came while polling: creep back towards less polling. */
static inline void fovea_pacing_caught(fovea_pacing *p) { p->margin_ns = fovea_pacing_clamp(p, p->margin_ns - p->margin_ns / 64); }
/* Whether polling pays: the rate is known and the margin within FOVEA_PACING_MAX_POLL_NS. */
static inline int fovea_pacing_worth_polling(const fovea_pacing *p)
{
    return fovea_pacing_known(p) && p->margin_ns <= FOVEA_PACING_MAX_POLL_NS;
}
/* A wait went to the futex because polling did not pay: creep back, as a catch does. */
static inline void fovea_pacing_unpolled(fovea_pacing *p) { fovea_pacing_caught(p); }

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_PACING_H */

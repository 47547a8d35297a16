/*
 * The few operating-system pieces every Fovea implementation (daemon, C
 * client, adaptors, tools) needs, in one place: the monotonic clock all
 * timestamps use and sleeps on it, the default runtime folder, and futex
 * wait/wake on the ring's 32-bit notify words (docs/protocol.md §4.5).
 * Linux, libc only.
 */
#ifndef FOVEA_OS_H
#define FOVEA_OS_H

#include <errno.h>
#include <linux/futex.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#ifdef __cplusplus
extern "C" {
#endif

/* CLOCK_MONOTONIC in ns: the clock of every t_host_ns. */
static inline int64_t fovea_mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* Sleeps until CLOCK_MONOTONIC reaches t_ns (a signal does not cut it short). */
static inline void fovea_sleep_until_ns(int64_t t_ns)
{
    struct timespec ts = {(time_t)(t_ns / 1000000000), (long)(t_ns % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

/* Gives the calling thread a 1 µs timer slack: for a thread whose timer
 * sleeps are a clock (a timer-paced device, a paced waiter), where the
 * default 50 µs would make every wake-up late by as much. Best effort. */
static inline void fovea_precise_timers(void)
{
    prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
}

/* $FOVEA_RUNTIME_DIR, else $XDG_RUNTIME_DIR/fovea, else /run/fovea. */
static inline void fovea_default_runtime_dir(char *out, size_t cap)
{
    const char *e = getenv("FOVEA_RUNTIME_DIR");
    const char *x = getenv("XDG_RUNTIME_DIR");
    if (e && *e) snprintf(out, cap, "%s", e);
    else if (x && *x) snprintf(out, cap, "%s/fovea", x);
    else snprintf(out, cap, "/run/fovea");
}

/* Sleeps while *word == expected, at most timeout_ns (< 0: no limit). A
 * shared futex: it works on the read-only mapping readers have. */
static inline void fovea_futex_wait(const uint32_t *word, uint32_t expected, int64_t timeout_ns)
{
    struct timespec ts = {(time_t)(timeout_ns / 1000000000), (long)(timeout_ns % 1000000000)};
    syscall(SYS_futex, word, FUTEX_WAIT, expected, timeout_ns < 0 ? NULL : &ts, NULL, 0);
}

/* Wakes up to n waiters of word; returns how many woke (< 0: error). */
static inline int fovea_futex_wake(const uint32_t *word, int n)
{
    return (int)syscall(SYS_futex, word, FUTEX_WAKE, n, NULL, NULL, 0);
}

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_OS_H */

/*
 * libfovea: the stable C ABI for Fovea clients.
 *
 * A client attaches to a running fovead through shared memory (lowest
 * latency, same machine) or subscribes over UDP. Every call returns a
 * fovea_result (0 = ok, negative = error) and never aborts; the last error's
 * message is available from fovea_last_error() on the same thread.
 *
 * Typical use:
 *   fovea_client *c; fovea_open(&c, NULL);
 *   fovea_subscribe(c, FOVEA_STREAM_GAZE_FILTERED);      // declare the need
 *   fovea_reader *r; fovea_reader_open(c, FOVEA_STREAM_GAZE_FILTERED, &r);
 *   fovea_gaze_sample s;
 *   if (fovea_wait(r, 100) == FOVEA_OK && fovea_latest(r, &s, sizeof s) == FOVEA_OK) ...
 *
 * When the daemon restarts, readers reattach by themselves to the new segment
 * (fovea_generation() changes), the client redeclares its subscriptions, and
 * cursors restart at the new daemon's first record.
 *
 * Thread safety: fovea_control and fovea_(un)subscribe may be called from any
 * thread; a client's readers, and a fovea_udp, belong to one thread at a time.
 */
#ifndef FOVEA_H
#define FOVEA_H

#include <stddef.h>
#include <stdint.h>

#include "fovea_command.h"
#include "fovea_protocol.h"
#include "fovea_seat.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define FOVEA_API __attribute__((visibility("default")))
#else
#define FOVEA_API
#endif

/* The ABI version: the SONAME is libfovea.so.FOVEA_ABI_VERSION (CMake reads
 * this line; nothing else states the number). It changes only when a 1.x
 * program would break; new calls and new struct fields do not change it.
 * Structs a caller passes in or gets filled start with their own size
 * (`size`, set to sizeof by the caller), so later fields can be added. */
#define FOVEA_ABI_VERSION 1

typedef enum fovea_result {
    FOVEA_OK = 0,
    FOVEA_ERR_NO_DAEMON = -1,   /* no segment / control socket: daemon not running */
    FOVEA_ERR_PROTOCOL = -2,    /* magic or version mismatch, malformed data */
    FOVEA_ERR_TIMEOUT = -3,     /* nothing arrived within the timeout */
    FOVEA_ERR_NO_DATA = -4,     /* stream has no record yet */
    FOVEA_ERR_ARGUMENT = -5,    /* bad argument (NULL, unknown stream, small buffer) */
    FOVEA_ERR_SYSTEM = -6,      /* a system call failed; message has errno text */
    FOVEA_ERR_DAEMON = -7,      /* the daemon answered with an error */
    FOVEA_ERR_RESTARTED = -8,   /* daemon restarted; reader reattached, cursor reset */
    FOVEA_ERR_STALE = -9        /* the daemon's heartbeat stopped (stopped or hung daemon) */
} fovea_result;

/* A wait reports FOVEA_ERR_STALE when no record came and the segment's
 * heartbeat (updated every 100 ms) has not moved for this long. */
#define FOVEA_STALE_MS 1000

/* Message of the last failed call on this thread ("" if none). */
FOVEA_API const char *fovea_last_error(void);
FOVEA_API const char *fovea_result_name(int result);
FOVEA_API int fovea_abi_version(void);

/* ---------------------------------------------------------- shared memory */

typedef struct fovea_client fovea_client;
typedef struct fovea_reader fovea_reader;

/* runtime_dir: NULL = $FOVEA_RUNTIME_DIR, else $XDG_RUNTIME_DIR/fovea, else /run/fovea. */
FOVEA_API int fovea_open(fovea_client **out, const char *runtime_dir);
FOVEA_API void fovea_close(fovea_client *c);

/* Generation of the daemon currently attached (changes on daemon restart). */
FOVEA_API uint64_t fovea_generation(const fovea_client *c);
/* Header copy (streams, heartbeat, clock offset). */
FOVEA_API int fovea_header(fovea_client *c, fovea_shm_header *out);
/* Stream id by name ("gaze", "gaze.filtered", "gaze@hmd", ...): any stream
 * of the segment, classic or not. Ids are stable for one daemon generation. */
FOVEA_API int fovea_stream_find(fovea_client *c, const char *name, uint32_t *stream_id);
/* The same (the 1.0 name of the call). */
FOVEA_API int fovea_stream_by_name(fovea_client *c, const char *name, uint32_t *stream_id);

/* One stream as the segment describes it. */
typedef struct fovea_stream_info {
    size_t size;           /* caller sets sizeof(fovea_stream_info) */
    uint32_t id;
    uint32_t record_type;  /* fovea_record_type; may be one this library does not know */
    uint32_t record_size;  /* bytes of one record in the segment */
    uint32_t known_size;   /* bytes a reader copies: record_size, or the known prefix;
                              0 if a known type's record is shorter than this library's */
    uint32_t slot_count;
    uint32_t active;       /* 1 while its producer runs */
    uint64_t published;    /* records published so far */
    char name[FOVEA_STREAM_NAME_MAX];
} fovea_stream_info;

/* Number of streams (ids 0 .. count-1) of the attached segment. */
FOVEA_API uint32_t fovea_stream_count(fovea_client *c);
/* Describes stream id (fills at most info->size bytes). */
FOVEA_API int fovea_stream_info_get(fovea_client *c, uint32_t stream_id, fovea_stream_info *info);

/* Declare / withdraw the need for a derived stream. The daemon computes a
 * derived stream only while someone needs it; the declaration lasts while
 * this client is open. */
FOVEA_API int fovea_subscribe(fovea_client *c, uint32_t stream_id);
FOVEA_API int fovea_unsubscribe(fovea_client *c, uint32_t stream_id);

/* A reader is a cursor on one stream; it starts at the newest record. After
 * a daemon restart it follows the stream of the same name. */
FOVEA_API int fovea_reader_open(fovea_client *c, uint32_t stream_id, fovea_reader **out);
FOVEA_API void fovea_reader_close(fovea_reader *r);

/* Bytes of one record as the reader delivers it: the stream's record size,
 * or the prefix this library knows when a newer daemon's records are longer. */
FOVEA_API size_t fovea_reader_record_size(const fovea_reader *r);

/* Copy the newest record (cap >= record size) and move the cursor past it. */
FOVEA_API int fovea_latest(fovea_reader *r, void *record, size_t cap);

/* Copy records published since the cursor, oldest first, as many as fit in
 * cap bytes. *n = records copied; *lost += records overwritten before they
 * were read (a reader that falls behind never delays the writer). */
FOVEA_API int fovea_read_new(fovea_reader *r, void *records, size_t cap, size_t *n, uint64_t *lost);

/* Block until a record newer than the cursor exists, up to timeout_ms
 * (-1 = forever) without spinning (futex). Returns FOVEA_OK, FOVEA_ERR_TIMEOUT,
 * or FOVEA_ERR_STALE once the daemon's heartbeat has stood still for
 * FOVEA_STALE_MS with no record (a SIGSTOPped or hung daemon; waiting again
 * waits another FOVEA_STALE_MS). */
FOVEA_API int fovea_wait(fovea_reader *r, int timeout_ms);
/* Same, busy-polling: lowest latency, burns a core. Reports staleness too. */
FOVEA_API int fovea_wait_spin(fovea_reader *r, int timeout_ms);
/* Same, paced: from the stream's record times the reader predicts when the
 * next record is due, sleeps on a timer (not the futex) until a margin before
 * that and polls from there. It sees the record about as soon as a spinning
 * reader does, and the daemon makes no wake-up system call for it (none on
 * the device's path). The margin adapts: it doubles when the timer woke after
 * the record was in and shrinks slowly while records come during the poll,
 * between 20 µs and half a period. While the rate is not yet known (the first
 * records), after a pause, or when a record is later than its due time plus
 * max(margin, period/4), it sleeps on the futex as fovea_wait does. CPU cost:
 * about margin/period of a core (fovea_wait_paced_stats tells). For streams
 * with a steady rate (a tracker's gaze); results as fovea_wait. The first
 * call on a thread sets that thread's timer slack to 1 µs (PR_SET_TIMERSLACK;
 * the default 50 µs would make every timer wake-up late by as much). */
FOVEA_API int fovea_wait_paced(fovea_reader *r, int timeout_ms);

/* What a reader's paced waits did, since it was opened. */
typedef struct fovea_wait_stats {
    uint32_t size;          /* set to sizeof(fovea_wait_stats) before the call */
    uint32_t reserved;
    uint64_t waits;         /* fovea_wait_paced calls that returned FOVEA_OK */
    uint64_t ready;         /*   ... with a record already there at the call */
    uint64_t caught;        /*   ... with the record arriving while polling */
    uint64_t overslept;     /*   ... with the record in before the timer woke */
    uint64_t futex;         /*   ... after sleeping on the futex (rate unknown, record late) */
    uint64_t poll_ns;       /* time spent polling, all calls */
    int64_t period_ns;      /* the stream's record period as estimated, 0 = not yet */
    int64_t margin_ns;      /* how early the timer wakes before a record is due */
} fovea_wait_stats;
FOVEA_API int fovea_wait_paced_stats(const fovea_reader *r, fovea_wait_stats *st);

/* ------------------------------------------------------------------ UDP */

typedef struct fovea_udp fovea_udp;

typedef struct fovea_udp_options {
    const char *host;      /* daemon address, NULL = 127.0.0.1 */
    uint16_t port;         /* 0 = FOVEA_UDP_DEFAULT_PORT */
    uint32_t stream_mask;  /* 1u << stream id per wanted stream */
    uint32_t max_rate_hz;  /* 0 = every record */
    uint32_t batch;        /* records per datagram, 0 = 1 */
    uint32_t lease_ms;     /* 0 = 5000 */
} fovea_udp_options;

/* Protocol 1.0's options (classic streams, by mask). */
FOVEA_API int fovea_udp_open(fovea_udp **out, const fovea_udp_options *opt);

/* Options of fovea_udp_open_config: any stream, by id or by name. Zero-
 * initialise, set size = sizeof(fovea_udp_config), then what you need. */
typedef struct fovea_udp_config {
    size_t size;                /* sizeof(fovea_udp_config) as the caller was compiled */
    const char *host;           /* daemon address, NULL = 127.0.0.1 */
    uint16_t port;              /* 0 = FOVEA_UDP_DEFAULT_PORT */
    uint32_t max_rate_hz;       /* 0 = every record */
    uint32_t batch;             /* records per datagram, 0 = 1 */
    uint32_t lease_ms;          /* 0 = 5000 */
    const uint32_t *stream_ids; /* wanted streams by id (of one daemon generation); may be NULL */
    size_t stream_id_count;
    /* Added after the first version (a caller built with that shorter struct
     * leaves these out, and is served as before): wanted streams by name ("gaze", "gaze@hmd"); classic names map to their
     * ids, others are looked up in the daemon's stream table over UDP before
     * subscribing and again after a daemon restart (ids may move). */
    const char *const *stream_names;
    size_t stream_name_count;
} fovea_udp_config;

/* The first version's size (up to stream_id_count): still accepted. */
#define FOVEA_UDP_CONFIG_MIN_SIZE offsetof(fovea_udp_config, stream_names)

/* Subscribes to stream_ids and stream_names together (1 ..
 * FOVEA_SUBSCRIBE_MAX_IDS streams): in protocol 1.0 when every one is a
 * classic stream (any daemon answers), else in 1.1. Records of types this
 * library does not know are skipped; longer records than it knows arrive as
 * their known prefix. */
FOVEA_API int fovea_udp_open_config(fovea_udp **out, const fovea_udp_config *cfg);
FOVEA_API void fovea_udp_close(fovea_udp *u);

/* Receive one datagram's records (renewing the lease when due). *stream_id and
 * *n describe what arrived; *lost accumulates datagrams missed. timeout_ms 0
 * takes what is already there without blocking; < 0 waits for ever. */
FOVEA_API int fovea_udp_recv(fovea_udp *u, void *records, size_t cap, uint32_t *stream_id,
                             size_t *n, uint64_t *lost, int timeout_ms);
FOVEA_API int fovea_udp_fd(const fovea_udp *u);
/* The daemon generation of the subscription's latest ACK or data: it changes
 * when the daemon restarted, whose stream ids may differ. */
FOVEA_API uint64_t fovea_udp_generation(const fovea_udp *u);

/* Options of fovea_udp_streams. Zero-initialise, set size. */
typedef struct fovea_udp_query {
    size_t size;          /* sizeof(fovea_udp_query) as the caller was compiled */
    const char *host;     /* daemon address, NULL = 127.0.0.1 */
    uint16_t port;        /* 0 = FOVEA_UDP_DEFAULT_PORT */
    uint32_t timeout_ms;  /* per try (three per page), 0 = 300 */
    uint64_t generation;  /* out: the daemon generation the listed ids belong to */
} fovea_udp_query;

/* The daemon's streams over UDP (docs/protocol.md §5.3), for a client that
 * has no segment to read (another host): *total = how many the daemon has;
 * infos[0 .. min(cap, total)) are filled, info_size bytes apart (pass
 * sizeof(fovea_stream_info)). Over UDP, slot_count and published are 0. */
FOVEA_API int fovea_udp_streams(fovea_udp_query *q, fovea_stream_info *infos, size_t info_size, size_t cap,
                                size_t *total);

/* ----------------------------------------------------------- clock sync */

/* Maps the daemon's timestamps (t_host_ns etc.: CLOCK_MONOTONIC of the
 * daemon's host) to this client's clock, for a client on another host, by
 * NTP-style exchanges over UDP (docs/protocol.md §5.2, docs/sessions.md
 * "Clock sync"). Each fovea_clock_sync_run sends `probes` requests and keeps
 * the one with the smallest round trip: offset = daemon - local, true within
 * +-uncertainty (half that round trip). Runs spread over time also give the
 * drift (the offset's rate of change) by a weighted line fit, with a
 * worst-case bound derived from each run's uncertainty. Rerun every few
 * seconds to minutes, as LSL's time correction does. One thread at a time. */
typedef struct fovea_clock_sync fovea_clock_sync;

typedef struct fovea_clock_config {
    size_t size;               /* sizeof(fovea_clock_config) as the caller was compiled */
    const char *host;          /* daemon address, NULL = 127.0.0.1 */
    uint16_t port;             /* 0 = FOVEA_UDP_DEFAULT_PORT */
    uint32_t probes;           /* exchanges per run, 0 = 8 */
    uint32_t interval_ms;      /* gap between the exchanges of a run, 0 = 2 */
    uint32_t timeout_ms;       /* wait for one reply, 0 = 200 */
    uint32_t history;          /* runs kept for the drift fit, 0 = 32 */
    /* The clock to map to: NULL = CLOCK_MONOTONIC (ns). Any monotonic ns clock
     * works (a game engine's, CLOCK_REALTIME if it does not step). */
    int64_t (*clock)(void *ctx);
    void *clock_ctx;
} fovea_clock_config;

typedef struct fovea_clock_estimate {
    size_t size;              /* caller sets sizeof(fovea_clock_estimate) */
    int64_t offset_ns;        /* daemon - local at ref_daemon_ns */
    int64_t uncertainty_ns;   /* |true offset - offset_ns| <= this at ref_daemon_ns */
    int64_t rtt_ns;           /* round trip of the exchange used (daemon's own time excluded) */
    int64_t ref_daemon_ns;    /* daemon time the offset refers to (midpoint of that exchange) */
    double drift_ppm;         /* d(offset)/dt in 1e-6; 0 until two runs lie 100 ms apart */
    double drift_bound_ppm;   /* worst-case |true drift - drift_ppm| (0 while drift is unknown) */
    uint32_t runs;            /* runs in the drift fit */
    uint32_t answered;        /* replies of the last run */
    uint32_t drift_valid;     /* 1 once drift_ppm is estimated */
    uint32_t reserved;
} fovea_clock_estimate;

FOVEA_API int fovea_clock_sync_open(fovea_clock_sync **out, const fovea_clock_config *cfg);
FOVEA_API void fovea_clock_sync_close(fovea_clock_sync *s);
/* One run of exchanges; updates the estimate and copies it to *out (may be
 * NULL). FOVEA_ERR_NO_DAEMON when no reply came, FOVEA_ERR_DAEMON when the
 * daemon does not know the request (a daemon before clock sync). */
FOVEA_API int fovea_clock_sync_run(fovea_clock_sync *s, fovea_clock_estimate *out);
/* The current estimate; FOVEA_ERR_NO_DATA before the first successful run. */
FOVEA_API int fovea_clock_sync_estimate(const fovea_clock_sync *s, fovea_clock_estimate *out);
/* The client's clock (the configured one) now. */
FOVEA_API int64_t fovea_clock_sync_now(const fovea_clock_sync *s);
/* Daemon time -> local time and back, with the drift applied. */
FOVEA_API int64_t fovea_clock_to_local(const fovea_clock_estimate *e, int64_t t_daemon_ns);
FOVEA_API int64_t fovea_clock_to_daemon(const fovea_clock_estimate *e, int64_t t_local_ns);
/* The bound on fovea_clock_to_local's error for daemon time t:
 * uncertainty + drift bound * |t - ref| (+ the drift itself while unknown,
 * assumed below 0.1 %: FOVEA_CLOCK_DRIFT_MAX_PPM). */
FOVEA_API int64_t fovea_clock_bound(const fovea_clock_estimate *e, int64_t t_daemon_ns);
#define FOVEA_CLOCK_DRIFT_MAX_PPM 1000.0

/* ------------------------------------------------------------- decoding */

/* Validates one datagram of buf[0..len): magic, major version, header size,
 * kind, body sizes, and for DATA count * record_size == body and a record no
 * shorter than its type's (when the type is known). On success *hdr is the
 * header and *body, *body_len the bytes after the header (its own size). */
FOVEA_API int fovea_decode_datagram(const void *buf, size_t len, fovea_dgram_header *hdr,
                                    const void **body, size_t *body_len);

/* Validates a segment against the size of its mapping: magic, major version,
 * header size, the stream table and every stream descriptor (rings inside
 * it). h points at the start of the whole mapping of mapping_size bytes.
 * Streams of unknown record types are valid (readers skip them). */
FOVEA_API int fovea_check_header(const fovea_shm_header *h, size_t mapping_size);

/* For other readers of a segment mapping (the pure-Python client): guards
 * [base, base + size) against SIGBUS when the segment's file is truncated
 * under it (the pages then read as zeros). Returns a slot, or -1. */
FOVEA_API int fovea_shm_guard(const void *base, size_t size);
/* 1 once a truncation hit the guarded mapping; unguard before munmap. */
FOVEA_API int fovea_shm_guard_tripped(int slot);
FOVEA_API void fovea_shm_unguard(int slot);
/* An acquire fence (orders earlier loads before later ones): the seqlock
 * read's fences for a reader that copies with plain loads (the pure-Python
 * client on a weakly ordered CPU such as aarch64). */
FOVEA_API void fovea_acquire_fence(void);

/* ------------------------------------------------------------- control */

/* Send one JSON request line to the control socket and copy the JSON answer
 * (NUL-terminated) into response. Answers look like {"ok":true,...} or
 * {"ok":false,"error":"..."}; the latter returns FOVEA_ERR_DAEMON. */
FOVEA_API int fovea_control(fovea_client *c, const char *request, char *response, size_t cap);

/* ------------------------------------------------------------- commands */

/* Commands to devices (actuators) over RUNTIME/command: one fovea_command
 * per call, its reply in *reply (protocol/fovea_command.h, docs/protocol.md
 * "Commands"). Returns FOVEA_OK when accepted or clamped (reply->status
 * says which), FOVEA_ERR_DAEMON when refused (reply->reason and
 * fovea_last_error() say why). Needs the operator role. */
typedef struct fovea_commander fovea_commander;
FOVEA_API int fovea_command_open(fovea_commander **out, const char *runtime_dir);
FOVEA_API void fovea_command_close(fovea_commander *c);
FOVEA_API int fovea_command_send(fovea_commander *c, const char *device, uint16_t op, const double *target,
                                 uint32_t axis_count, fovea_command_reply *reply);
FOVEA_API int fovea_actuator_set_target(fovea_commander *c, const char *device, const double *target,
                                        uint32_t axis_count, fovea_command_reply *reply);
FOVEA_API int fovea_actuator_stop(fovea_commander *c, const char *device, fovea_command_reply *reply);
FOVEA_API int fovea_actuator_neutral(fovea_commander *c, const char *device, fovea_command_reply *reply);

/* ---- the motion seat (docs/seat.md) ----
 * The daemon's envelope shapes every target; these only ask. The lease is
 * the connection's: acquire it (or send a motion command while the seat is
 * free), then keep sending within the seat's watchdog_ms (default 100 ms;
 * fovea_seat_acquire again is a keepalive that moves nothing), else the seat
 * returns to neutral and the lease ends. Closing the commander ends it too.
 * Angles in degrees: pitch positive nose up, roll positive right side down. */
FOVEA_API int fovea_seat_acquire(fovea_commander *c, const char *seat, fovea_command_reply *reply);
FOVEA_API int fovea_seat_release(fovea_commander *c, const char *seat, fovea_command_reply *reply);
FOVEA_API int fovea_seat_move(fovea_commander *c, const char *seat, double pitch_deg, double roll_deg,
                              fovea_command_reply *reply);
/* A burst toward (pitch, roll): peak_accel_dps2 and duration_s 0 = as fast
 * as the envelope allows; reply->applied[2] is the planned duration. */
FOVEA_API int fovea_seat_burst(fovea_commander *c, const char *seat, double pitch_deg, double roll_deg,
                               double peak_accel_dps2, double duration_s, fovea_command_reply *reply);
/* Motion cueing: vehicle specific force (m/s^2, x fwd, y left, z up) and
 * angular velocity (rad/s); angular_velocity may be NULL (zero). */
FOVEA_API int fovea_seat_cue(fovea_commander *c, const char *seat, const double specific_force[3],
                             const double angular_velocity[3], fovea_command_reply *reply);
FOVEA_API int fovea_seat_neutral(fovea_commander *c, const char *seat, fovea_command_reply *reply);
FOVEA_API int fovea_seat_stop(fovea_commander *c, const char *seat, fovea_command_reply *reply);

/* ---- gaze at display time (stream gaze.predicted) ----
 * Evaluates a fovea_gaze_prediction at t_ns (same clock as its t0_ns, e.g.
 * the frame's scan-out time): fixation holds, pursuit extrapolates linearly,
 * a saccade follows a minimum-jerk profile to its predicted landing point and
 * stays there after the predicted landing time. Pure function, no client
 * needed. Returns FOVEA_OK with out->valid = 1, or FOVEA_ERR_NO_DATA with
 * out->valid = 0 and NaN positions when the record is not valid, t is
 * before t0 or beyond t0 + max_horizon_ms (nothing is invented);
 * FOVEA_ERR_ARGUMENT for NULL pointers or a record of another type. */
typedef struct fovea_gaze_estimate {
    float x_px, y_px;     /* predicted gaze, screen px (NaN when not valid) */
    float x_norm, y_norm; /* the same in [0,1] screen units */
    float horizon_ms;     /* t - t0 */
    float confidence;     /* 0..1: the record's, falling linearly to 0 at max_horizon_ms */
    float error_deg;      /* expected error: error0 + error_rate * horizon */
    uint32_t phase;       /* FOVEA_PRED_* of the record */
    uint32_t valid;       /* 1 when the estimate may be used */
} fovea_gaze_estimate;

FOVEA_API int fovea_predict_gaze(const fovea_gaze_prediction *p, int64_t t_ns, fovea_gaze_estimate *out);

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_H */

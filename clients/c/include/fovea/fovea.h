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
    FOVEA_ERR_RESTARTED = -8    /* daemon restarted; reader reattached, cursor reset */
} fovea_result;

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
 * (-1 = forever) without spinning (futex). Returns FOVEA_OK or FOVEA_ERR_TIMEOUT. */
FOVEA_API int fovea_wait(fovea_reader *r, int timeout_ms);
/* Same, busy-polling: lowest latency, burns a core. */
FOVEA_API int fovea_wait_spin(fovea_reader *r, int timeout_ms);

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

/* Options of fovea_udp_open_config: any stream, by id. Zero-initialise, set
 * size = sizeof(fovea_udp_config), then what you need. */
typedef struct fovea_udp_config {
    size_t size;                /* sizeof(fovea_udp_config) as the caller was compiled */
    const char *host;           /* daemon address, NULL = 127.0.0.1 */
    uint16_t port;              /* 0 = FOVEA_UDP_DEFAULT_PORT */
    uint32_t max_rate_hz;       /* 0 = every record */
    uint32_t batch;             /* records per datagram, 0 = 1 */
    uint32_t lease_ms;          /* 0 = 5000 */
    const uint32_t *stream_ids; /* wanted streams (ids from fovea_stream_find or the daemon's list) */
    size_t stream_id_count;     /* 1 .. FOVEA_SUBSCRIBE_MAX_IDS */
} fovea_udp_config;

/* Subscribes in protocol 1.0 when every id is a classic stream (any daemon
 * answers), else in 1.1. Records of types this library does not know are
 * skipped; longer records than it knows arrive as their known prefix. */
FOVEA_API int fovea_udp_open_config(fovea_udp **out, const fovea_udp_config *cfg);
FOVEA_API void fovea_udp_close(fovea_udp *u);

/* Receive one datagram's records (renewing the lease when due). *stream_id and
 * *n describe what arrived; *lost accumulates datagrams missed. */
FOVEA_API int fovea_udp_recv(fovea_udp *u, void *records, size_t cap, uint32_t *stream_id,
                             size_t *n, uint64_t *lost, int timeout_ms);
FOVEA_API int fovea_udp_fd(const fovea_udp *u);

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

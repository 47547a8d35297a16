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

#include "fovea_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define FOVEA_API __attribute__((visibility("default")))
#else
#define FOVEA_API
#endif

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
/* Stream id by name ("gaze", "gaze.filtered", ...). */
FOVEA_API int fovea_stream_by_name(fovea_client *c, const char *name, uint32_t *stream_id);

/* Declare / withdraw the need for a derived stream. The daemon computes a
 * derived stream only while someone needs it; the declaration lasts while
 * this client is open. */
FOVEA_API int fovea_subscribe(fovea_client *c, uint32_t stream_id);
FOVEA_API int fovea_unsubscribe(fovea_client *c, uint32_t stream_id);

/* A reader is a cursor on one stream; it starts at the newest record. */
FOVEA_API int fovea_reader_open(fovea_client *c, uint32_t stream_id, fovea_reader **out);
FOVEA_API void fovea_reader_close(fovea_reader *r);

/* Bytes of one record of the reader's stream. */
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

FOVEA_API int fovea_udp_open(fovea_udp **out, const fovea_udp_options *opt);
FOVEA_API void fovea_udp_close(fovea_udp *u);

/* Receive one datagram's records (renewing the lease when due). *stream_id and
 * *n describe what arrived; *lost accumulates datagrams missed. */
FOVEA_API int fovea_udp_recv(fovea_udp *u, void *records, size_t cap, uint32_t *stream_id,
                             size_t *n, uint64_t *lost, int timeout_ms);
FOVEA_API int fovea_udp_fd(const fovea_udp *u);

/* ------------------------------------------------------------- decoding */

/* Validates one datagram of buf[0..len): magic, version, kind, sizes, and for
 * DATA the record size of the stream and count * record_size == body. On
 * success *hdr is the header and *body, *body_len the bytes after it. */
FOVEA_API int fovea_decode_datagram(const void *buf, size_t len, fovea_dgram_header *hdr,
                                    const void **body, size_t *body_len);

/* Validates a segment header against the size of its mapping: magic,
 * version, and every stream descriptor (record sizes, rings inside it). */
FOVEA_API int fovea_check_header(const fovea_shm_header *h, size_t mapping_size);

/* ------------------------------------------------------------- control */

/* Send one JSON request line to the control socket and copy the JSON answer
 * (NUL-terminated) into response. Answers look like {"ok":true,...} or
 * {"ok":false,"error":"..."}; the latter returns FOVEA_ERR_DAEMON. */
FOVEA_API int fovea_control(fovea_client *c, const char *request, char *response, size_t cap);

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

/*
 * Fovea wire protocol, version 1.1 (major 1, minor 1).
 *
 * The single source of truth for record types, stream ids, the shared-memory
 * segment layout and the UDP datagram layout. Plain C11, no dependencies, usable
 * from C and C++. docs/protocol.md explains every field; protocol/vectors/ holds
 * binary test vectors with their decoded values.
 *
 * Rules: every struct is fixed-size and 8-byte aligned, contains no pointers,
 * and is little-endian on the wire. Unused float fields are NaN, unused int64
 * timestamps are FOVEA_TIME_NONE. Sizes and offsets are pinned by static_assert
 * at the bottom, so any change to this file that alters the layout fails to
 * compile instead of silently breaking clients.
 *
 * Evolution (docs/protocol.md section 8): the major version changes only for a
 * break; a minor version adds. A reader of minor m accepts any minor: it skips
 * streams, record types and datagram kinds it does not know, copies the known
 * prefix of records longer than it knows, and finds what follows a header at
 * the header's own size. Fields added in a minor take bytes earlier minors
 * wrote as zero.
 */
#ifndef FOVEA_PROTOCOL_H
#define FOVEA_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FOVEA_PROTOCOL_VERSION 1u /* major: a change breaks every client */
#define FOVEA_PROTOCOL_MINOR 1u   /* minor: 1.1 adds the stream table, 1.1 datagrams */

/* "FOVEASHM" read as a little-endian uint64. */
#define FOVEA_SHM_MAGIC 0x4D48534145564F46ull
/* "FOVD" read as a little-endian uint32. */
#define FOVEA_DGRAM_MAGIC 0x44564F46u

#define FOVEA_TIME_NONE INT64_MIN

/* ---------------------------------------------------------------- records */

typedef enum fovea_record_type {
    FOVEA_REC_GAZE = 1,          /* fovea_gaze_sample: raw binocular gaze      */
    FOVEA_REC_GAZE_FILTERED = 2, /* fovea_gaze_sample: same shape, filtered    */
    FOVEA_REC_GAZE_3D = 3,       /* fovea_gaze3d: rays, vergence point         */
    FOVEA_REC_HEAD_POSE = 4,     /* fovea_head_pose                            */
    FOVEA_REC_EVENT = 5,         /* fovea_event: fixation, saccade, ...        */
    FOVEA_REC_METRICS = 6,       /* fovea_metrics: concentration and friends   */
    FOVEA_REC_DEVICE_STATUS = 7, /* fovea_device_status                        */
    FOVEA_REC_GAZE_PREDICTION = 8 /* fovea_gaze_prediction: gaze model at t0   */
} fovea_record_type;

/* Record types whose meaning lives in fovea_seat.h, numbered here so that
 * fovea_record_size() knows every record a daemon of this minor publishes
 * (a client that does not know a type skips it, over UDP too). */
#define FOVEA_REC_SEAT_STATE 17u /* fovea_seat_state (fovea_seat.h), stream "seat.state" */
#define FOVEA_REC_HEAD_WORLD 18u /* fovea_head_pose in the room frame, stream "head.world" */
#define FOVEA_SEAT_STATE_SIZE 80u /* sizeof(fovea_seat_state), asserted there */

/* The classic streams of protocol 1.0: they exist in every segment, at these
 * ids, with these names and record types. Protocol 1.1 adds streams at ids >=
 * FOVEA_STREAM_COUNT (found by name: "gaze@hmd", "seat.state", ...). */
typedef enum fovea_stream_id {
    FOVEA_STREAM_GAZE = 0,
    FOVEA_STREAM_GAZE_FILTERED = 1,
    FOVEA_STREAM_GAZE_3D = 2,
    FOVEA_STREAM_HEAD_POSE = 3,
    FOVEA_STREAM_EVENTS = 4,
    FOVEA_STREAM_METRICS = 5,
    FOVEA_STREAM_DEVICE_STATUS = 6,
    FOVEA_STREAM_COUNT = 7
} fovea_stream_id;

/* Descriptors inline in fovea_shm_header (1.0 layout); 1.1 keeps the classic
 * streams there and puts the others in the stream table. */
#define FOVEA_MAX_STREAMS 16u
/* Longest stream name, with its NUL: [a-z0-9_.]+ optionally "@" DEVICE. */
#define FOVEA_STREAM_NAME_MAX 32u

/* Common header of every record (32 bytes). */
typedef struct fovea_record_header {
    uint16_t type;      /* fovea_record_type */
    uint16_t size;      /* size of the whole record in bytes */
    uint16_t device_id; /* daemon-assigned id of the producing device */
    uint16_t flags;     /* per-type flags, 0 when unused */
    uint64_t seq;       /* per-stream sequence number, starts at 0, contiguous */
    int64_t t_host_ns;  /* CLOCK_MONOTONIC ns at host receive (read) time */
    int64_t t_device_ns; /* device's own clock in ns, FOVEA_TIME_NONE if none */
} fovea_record_header;

/* fovea_eye.valid bits */
#define FOVEA_EYE_GAZE 0x1u     /* x/y fields valid */
#define FOVEA_EYE_PUPIL 0x2u    /* pupil_mm valid */
#define FOVEA_EYE_POSITION 0x4u /* pos_mm valid */
#define FOVEA_EYE_DISTANCE 0x8u /* distance_mm valid */
#define FOVEA_EYE_RAW 0x10u     /* raw[] valid (device measure before calibration) */
#define FOVEA_EYE_BLINK 0x20u   /* eye closed / track loss reported by device */

/* One eye of a gaze sample (48 bytes). Screen origin is top-left, x right,
 * y down; normalized units are [0,1] across the configured screen. */
typedef struct fovea_eye {
    float x_norm, y_norm;
    float x_px, y_px;
    float pupil_mm;     /* pupil diameter, mm (device units if uncalibrated) */
    float pos_mm[3];    /* eye position in the tracker frame, mm */
    float distance_mm;  /* eye to screen distance, mm */
    float raw[2];       /* device measure (e.g. pupil-CR vector) */
    uint32_t valid;     /* FOVEA_EYE_* bits */
} fovea_eye;

#define FOVEA_EYE_LEFT 0
#define FOVEA_EYE_RIGHT 1

/* Raw or filtered binocular gaze (136 bytes). A monocular device fills the
 * eye it has and leaves the other's valid = 0. */
typedef struct fovea_gaze_sample {
    fovea_record_header h;
    fovea_eye eye[2];   /* [FOVEA_EYE_LEFT], [FOVEA_EYE_RIGHT] */
    uint64_t source_seq; /* raw: device sample counter; filtered: seq of the raw input */
} fovea_gaze_sample;

/* fovea_gaze3d.flags (in h.flags) */
#define FOVEA_G3D_VALID 0x1u        /* point is usable */
#define FOVEA_G3D_DEPTH_FLAGGED 0x2u /* near-parallel/diverging rays: cyclopean ray, depth clamped */
#define FOVEA_G3D_WORLD 0x4u        /* point_world valid (head pose applied) */
#define FOVEA_G3D_MONOCULAR 0x8u    /* only one eye available */

/* Binocular 3D gaze (136 bytes). Head frame: metres, x right, y up, -z forward
 * (OpenGL eye space), origin between the eyes. */
typedef struct fovea_gaze3d {
    fovea_record_header h;
    float origin[2][3];  /* per-eye ray origin, head frame, m */
    float dir[2][3];     /* per-eye unit ray direction, head frame */
    float point[3];      /* vergence point, head frame, m */
    float point_world[3]; /* vergence point, world frame, m */
    float miss_m;        /* closest-approach distance between the rays, m */
    float depth_m;       /* distance from the cyclopean eye to point, m */
    float vergence_deg;  /* angle between the rays */
    float quality;       /* 0..1, 1 = rays intersect well */
    uint32_t method;     /* fovea_vergence_method */
    uint32_t reserved;
    uint64_t source_seq; /* seq of the gaze sample it was computed from */
} fovea_gaze3d;

typedef enum fovea_vergence_method {
    FOVEA_VERGENCE_SCREEN_DISPARITY = 1, /* seed 001 equation 1 */
    FOVEA_VERGENCE_RAY_MIDPOINT = 2,     /* closest-approach midpoint */
    FOVEA_VERGENCE_FILTERED = 3          /* rays low-passed in angle space, then intersected */
} fovea_vergence_method;

/* fovea_head_pose.h.flags */
#define FOVEA_POSE_POSITION 0x1u
#define FOVEA_POSE_ORIENTATION 0x2u

/* Head pose (64 bytes). World frame in metres; quaternion w,x,y,z rotating
 * head-frame vectors into the world frame. */
typedef struct fovea_head_pose {
    fovea_record_header h;
    float position_m[3];
    float orientation[4]; /* w, x, y, z */
    uint32_t sensor;      /* bird address / sensor index */
} fovea_head_pose;

typedef enum fovea_event_type {
    FOVEA_EVENT_FIXATION = 1,
    FOVEA_EVENT_SACCADE = 2,
    FOVEA_EVENT_PSO = 3,
    FOVEA_EVENT_BLINK = 4,
    FOVEA_EVENT_PURSUIT = 5
} fovea_event_type;

typedef enum fovea_event_phase {
    FOVEA_PHASE_ONSET = 1, /* event started; offset fields not yet known */
    FOVEA_PHASE_OFFSET = 2 /* event ended; all fields final */
} fovea_event_phase;

/* Eye-movement event (88 bytes). */
typedef struct fovea_event {
    fovea_record_header h;
    uint16_t event_type;   /* fovea_event_type */
    uint16_t phase;        /* fovea_event_phase */
    uint32_t eye;          /* 0 left, 1 right, 2 binocular/cyclopean */
    int64_t onset_ns;      /* CLOCK_MONOTONIC */
    int64_t offset_ns;     /* FOVEA_TIME_NONE at onset */
    float amplitude_deg;
    float peak_velocity_dps;
    float duration_ms;
    float centroid_x_norm, centroid_y_norm;
    float centroid_x_px, centroid_y_px;
    uint32_t reserved;
} fovea_event;

/* fovea_metrics.valid bits, one per field */
#define FOVEA_MET_CONCENTRATION 0x1u
#define FOVEA_MET_FIXATION_RATE 0x2u
#define FOVEA_MET_FIXATION_MEAN 0x4u
#define FOVEA_MET_SACCADE_AMPLITUDE 0x8u
#define FOVEA_MET_DWELL 0x10u
#define FOVEA_MET_COEFFICIENT_K 0x20u
#define FOVEA_MET_IPA 0x40u
#define FOVEA_MET_LHIPA 0x80u
#define FOVEA_MET_PUPIL 0x100u

/* Derived metrics over a sliding window (88 bytes). */
typedef struct fovea_metrics {
    fovea_record_header h;
    int64_t window_ns;
    float concentration;        /* 0..1, see docs/accuracy.md */
    float fixation_rate_hz;
    float fixation_mean_ms;
    float saccade_amplitude_deg; /* mean over the window */
    float dwell_ms;             /* current dwell on the area around gaze */
    float coefficient_k;        /* Krejtz K, focal > 0 > ambient */
    float ipa_hz;
    float lhipa;
    float pupil_mm;             /* mean pupil over the window */
    uint32_t valid;             /* FOVEA_MET_* bits */
    float reserved[2];
} fovea_metrics;

typedef enum fovea_device_state {
    FOVEA_DEV_ABSENT = 0,
    FOVEA_DEV_OPENING = 1,
    FOVEA_DEV_STREAMING = 2,
    FOVEA_DEV_LOST = 3,    /* disappeared; retrying with backoff */
    FOVEA_DEV_STOPPED = 4,
    FOVEA_DEV_ERROR = 5    /* configuration or protocol error; see message */
} fovea_device_state;

/* Capability bits (fovea_device_status.capabilities). */
#define FOVEA_CAP_GAZE 0x1u
#define FOVEA_CAP_BINOCULAR 0x2u
#define FOVEA_CAP_PUPIL 0x4u
#define FOVEA_CAP_EYE_POSITION 0x8u
#define FOVEA_CAP_EYE_DISTANCE 0x10u
#define FOVEA_CAP_DEVICE_TIME 0x20u
#define FOVEA_CAP_HEAD_POSE 0x40u
#define FOVEA_CAP_RAW_MEASURE 0x80u
#define FOVEA_CAP_CALIBRATION 0x100u /* device calibrates itself */
#define FOVEA_CAP_ACTUATOR 0x200u    /* motion seat */

/* Device status (152 bytes), published on every state change. */
typedef struct fovea_device_status {
    fovea_record_header h;
    uint32_t state;        /* fovea_device_state */
    uint32_t capabilities; /* FOVEA_CAP_* */
    float nominal_rate_hz;
    float measured_rate_hz;
    int64_t lag_ns;        /* constant device lag, published by the adaptor */
    uint32_t error_code;   /* device-specific, 0 = none */
    uint32_t reserved;
    char name[32];         /* NUL-terminated device name from the config */
    char message[56];      /* NUL-terminated human-readable detail */
} fovea_device_status;

/* fovea_gaze_prediction.phase */
#define FOVEA_PRED_FIXATION 1u
#define FOVEA_PRED_PURSUIT 2u
#define FOVEA_PRED_SACCADE 3u

/* fovea_gaze_prediction.valid bits */
#define FOVEA_PRED_VALID 0x1u   /* position/velocity usable (the input at t0 was valid) */
#define FOVEA_PRED_LANDING 0x2u /* saccade onset, landing point and landing time set */

/* Gaze predicted at display time (136 bytes): the predictor's model state at
 * t0 (the time of the newest gaze sample it used), so that a client can
 * evaluate "gaze at time t" itself (fovea_predict_gaze in libfovea):
 *   fixation: x, y;  pursuit: x + vx·(t − t0);
 *   saccade: from (x, y) at t0 to the landing point along the profile
 *   s(tau) = minjerk(tau^profile_exp), tau = (t − saccade_onset_ns) /
 *   (landing_ns − saccade_onset_ns), minjerk(u) = 10u³ − 15u⁴ + 6u⁵.
 * Screen px, origin top-left. Without FOVEA_PRED_VALID nothing is predicted. */
typedef struct fovea_gaze_prediction {
    fovea_record_header h;
    int64_t t0_ns;            /* CLOCK_MONOTONIC (host) time of the newest gaze sample used */
    int64_t saccade_onset_ns; /* FOVEA_TIME_NONE unless FOVEA_PRED_LANDING */
    int64_t landing_ns;       /* predicted end of the saccade, idem */
    float x_px, y_px;         /* gaze at t0 */
    float vx_px_s, vy_px_s;   /* velocity at t0 (0 in fixation) */
    float onset_x_px, onset_y_px;     /* where the saccade started */
    float landing_x_px, landing_y_px; /* where it is predicted to land */
    float deg_per_px;         /* screen scale at the centre (error radii in px) */
    float confidence;         /* 0..1 at t0 */
    float error0_deg;         /* expected error at t0 */
    float error_rate_deg_s;   /* growth of the expected error per second of horizon */
    float max_horizon_ms;     /* beyond t0 + this the prediction is not valid */
    uint8_t phase;            /* FOVEA_PRED_* phase */
    uint8_t eye;              /* 0 left, 1 right, 2 binocular average */
    uint16_t valid;           /* FOVEA_PRED_* valid bits */
    float screen_w_px, screen_h_px; /* for normalized coordinates */
    float profile_exp;        /* saccade profile exponent (1 = minimum jerk; < 1 front-loaded) */
    uint32_t reserved;
    uint64_t source_seq;      /* seq of the gaze sample at t0 */
} fovea_gaze_prediction;

/* ------------------------------------------------------ shared memory */

/* Segment: one per daemon instance, named by fovea_shm_name() rules in
 * docs/protocol.md. Layout: fovea_shm_header, then each stream's ring at
 * stream.ring_offset: slot_count slots of slot_size bytes; each slot starts with
 * a fovea_slot_header (seqlock word) followed by the record. */

#define FOVEA_SHM_STATE_STARTING 0u
#define FOVEA_SHM_STATE_RUNNING 1u
#define FOVEA_SHM_STATE_CLOSED 2u /* daemon exited cleanly; reattach */

typedef struct fovea_stream_desc {
    uint32_t stream_id;   /* fovea_stream_id */
    uint32_t record_type; /* fovea_record_type */
    uint32_t record_size; /* bytes of one record */
    uint32_t slot_size;   /* bytes per slot: 8 + record_size, rounded to 64 */
    uint32_t slot_count;  /* power of two */
    uint32_t flags;       /* FOVEA_STREAM_ACTIVE when the producer runs */
    uint64_t ring_offset; /* from the segment start, 64-byte aligned */
    uint64_t write_seq;   /* atomic: number of records published (next seq) */
    uint32_t notify;      /* atomic futex word, incremented per publish */
    uint32_t demand;      /* atomic: number of subscribers declaring need */
    char name[32];        /* "gaze", "gaze.filtered", ... */
    uint64_t reserved[2];
} fovea_stream_desc;

#define FOVEA_STREAM_ACTIVE 0x1u

/* fovea_shm_header.wait_flags. COUNTED: the daemon FUTEX_WAKEs a notify word
 * only when some reader announced that it sleeps on it in the wait file
 * (fovea_wait_counts), and otherwise at most once per interval it chose, for
 * readers that do not announce (1.0 clients). docs/protocol.md §4.5. */
#define FOVEA_SHM_WAIT_COUNTED 0x1u

typedef struct fovea_shm_header {
    uint64_t magic;           /* FOVEA_SHM_MAGIC, written last at creation */
    uint32_t version;         /* FOVEA_PROTOCOL_VERSION */
    uint32_t header_size;     /* sizeof(fovea_shm_header) */
    uint64_t segment_size;    /* bytes of the whole segment */
    uint64_t generation;      /* changes on every daemon start */
    int64_t start_ns;         /* CLOCK_MONOTONIC at daemon start */
    int64_t heartbeat_ns;     /* atomic: CLOCK_MONOTONIC, updated every 100 ms */
    int64_t realtime_offset_ns; /* CLOCK_REALTIME - CLOCK_MONOTONIC */
    uint32_t state;           /* atomic: FOVEA_SHM_STATE_* */
    uint32_t stream_count;    /* used entries of streams[] (inline) */
    uint32_t notify_any;      /* atomic futex word, incremented per publish on any stream */
    uint32_t daemon_pid;
    /* 1.1 (1.0 wrote zero here). */
    uint32_t minor_version;   /* FOVEA_PROTOCOL_MINOR of the writer */
    uint32_t stream_total;    /* every stream; 0 (1.0): = stream_count */
    uint64_t stream_table_offset; /* descriptors of ids >= stream_count, 64-byte aligned */
    uint32_t stream_desc_size; /* bytes per stream-table entry, >= sizeof(fovea_stream_desc) */
    uint32_t wait_flags;      /* FOVEA_SHM_WAIT_*; 1.0: 0 (every publish wakes the notify words) */
    uint64_t reserved;
    /* Inline descriptors of ids 0 .. stream_count-1 (1.1: the classic seven). */
    fovea_stream_desc streams[FOVEA_MAX_STREAMS];
} fovea_shm_header;

/* The wait file, RUNTIME/FOVEA_WAIT_FILE (1.1, with FOVEA_SHM_WAIT_COUNTED):
 * the only shared memory readers write. A reader about to FUTEX_WAIT on a
 * stream's notify word adds 1 to waiters[stream id] (on notify_any: to any)
 * and takes it back when it wakes; the daemon skips the wake syscall while
 * the count is 0. Mode 0660: writable by the segment's readers. A reader who
 * corrupts it can only cost wakes or delay other futex readers by the
 * daemon's unannounced-wake interval; it never touches records. */
#define FOVEA_WAIT_FILE "wait"
/* "FOVWAIT1" read as a little-endian uint64. */
#define FOVEA_WAIT_MAGIC 0x3154494157564F46ull
#define FOVEA_WAIT_SLOTS 64u

typedef struct fovea_wait_counts {
    uint64_t magic;          /* FOVEA_WAIT_MAGIC, written last */
    uint64_t generation;     /* = fovea_shm_header.generation of its segment */
    uint32_t size;           /* sizeof(fovea_wait_counts) */
    uint32_t slots;          /* entries of waiters[] */
    uint32_t any;            /* atomic: readers asleep (or about to be) on notify_any */
    uint32_t reserved;
    uint32_t waiters[FOVEA_WAIT_SLOTS]; /* atomic, by stream id */
} fovea_wait_counts;

/* Seqlock word at the start of each slot. For record seq n the writer stores
 * 2n+1 before writing and 2n+2 after. A reader that wants record n reads the
 * word, copies the record, reads the word again: the copy is good only when
 * both reads equal 2n+2. A larger value means the slot was overwritten (lost). */
typedef struct fovea_slot_header {
    uint64_t lock;
} fovea_slot_header;

/* ------------------------------------------------------------- UDP */

#define FOVEA_DGRAM_MAX 1200u
#define FOVEA_UDP_DEFAULT_PORT 4747u

typedef enum fovea_dgram_kind {
    FOVEA_DGRAM_DATA = 1,        /* daemon -> client: records of one stream */
    FOVEA_DGRAM_SUBSCRIBE = 2,   /* client -> daemon: fovea_subscribe_body */
    FOVEA_DGRAM_UNSUBSCRIBE = 3, /* client -> daemon: no body */
    FOVEA_DGRAM_ACK = 4,         /* daemon -> client: fovea_ack_body */
    FOVEA_DGRAM_ERROR = 5,       /* daemon -> client: fovea_ack_body with status != 0 */
    /* 1.1 return-routability (docs/protocol.md §5.1): a subscriber that is not
     * on the daemon's host proves it receives at its address before it gets data. */
    FOVEA_DGRAM_CHALLENGE = 6,   /* daemon -> client: fovea_challenge_body */
    FOVEA_DGRAM_SUBSCRIBE_COOKIE = 7, /* client -> daemon: fovea_cookie_body, then a SUBSCRIBE body */
    FOVEA_DGRAM_TIME_REQUEST = 8, /* 1.1, client -> daemon: fovea_time_body (t0 set) */
    FOVEA_DGRAM_TIME_REPLY = 9,   /* 1.1, daemon -> client: the request's body with t1, t2 */
    FOVEA_DGRAM_STREAMS_REQUEST = 10, /* 1.1, client -> daemon: fovea_streams_body, then padding */
    FOVEA_DGRAM_STREAMS_REPLY = 11    /* 1.1, daemon -> client: fovea_streams_body, fovea_stream_entry[count] */
} fovea_dgram_kind;

/* Header of every datagram (40 bytes). 1.0 had u16 version and u16 kind; 1.1
 * splits each into two bytes whose high halves 1.0 always wrote as zero. */
typedef struct fovea_dgram_header {
    uint32_t magic;        /* FOVEA_DGRAM_MAGIC */
    uint8_t version;       /* FOVEA_PROTOCOL_VERSION (major) */
    uint8_t minor;         /* 1.0: 0. A 1.1 daemon answers each subscriber in its minor */
    uint8_t kind;          /* fovea_dgram_kind */
    uint8_t header_words;  /* header bytes / 8; 0 = 5 (40 bytes, 1.0). The body follows it */
    uint32_t stream_id;    /* DATA: stream of the records */
    uint16_t record_size;  /* DATA: bytes per record */
    uint16_t count;        /* DATA: records following the header */
    uint64_t generation;   /* daemon generation (0 from clients) */
    uint64_t dgram_seq;    /* DATA: per subscriber and stream, contiguous; gaps = loss */
    uint64_t first_seq;    /* DATA: seq of the first record */
} fovea_dgram_header;

/* 1.1: DATA datagrams of minor >= 1 carry this right after fovea_dgram_header
 * (header_words >= 6), so a receiver knows the type of any stream id. */
typedef struct fovea_dgram_ext {
    uint32_t record_type;  /* DATA: fovea_record_type of stream_id */
    uint32_t reserved;
} fovea_dgram_ext;

#define FOVEA_DGRAM_HEADER_1_1 (sizeof(fovea_dgram_header) + sizeof(fovea_dgram_ext))

/* Records per datagram (1.0 header; a 1.1 header is 8 bytes longer). */
#define FOVEA_UDP_MAX_RECORDS(record_size) \
    ((FOVEA_DGRAM_MAX - sizeof(fovea_dgram_header)) / (record_size))
#define FOVEA_UDP_MAX_RECORDS_1_1(record_size) \
    ((FOVEA_DGRAM_MAX - FOVEA_DGRAM_HEADER_1_1) / (record_size))

/* SUBSCRIBE body (24 bytes). A subscription replaces the previous one from the
 * same address and lasts lease_ms; clients renew it at half the lease. */
typedef struct fovea_subscribe_body {
    uint32_t stream_mask;  /* bit (1u << stream_id) per wanted stream */
    uint32_t max_rate_hz;  /* per stream; 0 = every record */
    uint32_t batch;        /* records per datagram, 1..FOVEA_UDP_MAX_RECORDS; 0 = 1 */
    uint32_t lease_ms;     /* requested lease; daemon clamps to [1000, 60000] */
    uint64_t client_nonce; /* echoed in the ACK */
} fovea_subscribe_body;

/* 1.1 SUBSCRIBE (minor >= 1): after fovea_subscribe_body comes this, then
 * id_count u32 stream ids (any id; stream_mask still names ids < 32). Bytes
 * after the ids are for later minors and are ignored. */
typedef struct fovea_subscribe_ext {
    uint32_t id_count;
    uint32_t reserved;
} fovea_subscribe_ext;

#define FOVEA_SUBSCRIBE_MAX_IDS \
    ((FOVEA_DGRAM_MAX - sizeof(fovea_dgram_header) - sizeof(fovea_subscribe_body) - \
      sizeof(fovea_subscribe_ext)) / 4)

/* ACK / ERROR body (16 bytes). */
typedef struct fovea_ack_body {
    uint64_t client_nonce;
    uint32_t lease_ms;     /* granted lease */
    uint32_t status;       /* 0 ok, else fovea_dgram_error */
} fovea_ack_body;

/* CHALLENGE body (24 bytes): the cookie of the subscriber's address and port,
 * valid for at least valid_ms; the nonce of the SUBSCRIBE it answers. */
typedef struct fovea_challenge_body {
    uint64_t client_nonce;
    uint64_t cookie;
    uint32_t valid_ms;
    uint32_t reserved;
} fovea_challenge_body;

/* SUBSCRIBE_COOKIE starts its body with this (16 bytes), then the SUBSCRIBE
 * body of the header's minor; an UNSUBSCRIBE from another host carries it as
 * its whole body. */
typedef struct fovea_cookie_body {
    uint64_t cookie;
    uint64_t reserved;
} fovea_cookie_body;

/* TIME_REQUEST / TIME_REPLY body (32 bytes): one NTP-style exchange for a
 * client that maps daemon timestamps (CLOCK_MONOTONIC of the daemon's host)
 * to its own clock. The client sends nonce and t0 (its clock at send; t1, t2
 * zero); the daemon answers at once, needing no subscription, with the same
 * bytes plus t1 (its CLOCK_MONOTONIC at receive) and t2 (at send). With t3 the
 * client's clock at receive: offset (daemon - client) = ((t1 - t0) + (t2 - t3))
 * / 2, within +-((t3 - t0) - (t2 - t1)) / 2 of the truth (docs/protocol.md §5.2). */
typedef struct fovea_time_body {
    uint64_t client_nonce; /* echoed */
    int64_t t0_client_ns;  /* echoed: the client's clock when it sent the request */
    int64_t t1_daemon_ns;  /* REPLY: daemon CLOCK_MONOTONIC when the request arrived */
    int64_t t2_daemon_ns;  /* REPLY: daemon CLOCK_MONOTONIC when the reply left */
} fovea_time_body;

/* STREAMS_REQUEST / STREAMS_REPLY (docs/protocol.md §5.3): the daemon's
 * stream table over UDP, for a client with no segment to read (another host).
 * The request names the first stream id it wants and is padded with zeros to
 * the size of the reply it can take; the reply holds the entries from `first`
 * on that fit in the request's length (never more than FOVEA_DGRAM_MAX), so a
 * reply is never larger than its request: nothing to amplify, no state kept.
 * A 64-byte request learns `total` alone; a client pages by `first`. Entries
 * start right after this body (24 bytes) and are entry_size apart: a later
 * minor may lengthen entries, not this body. */
typedef struct fovea_streams_body {
    uint64_t client_nonce; /* echoed */
    uint32_t first;        /* REQUEST: first stream id wanted; REPLY: id of the first entry */
    uint16_t total;        /* REPLY: streams the daemon has (REQUEST: 0) */
    uint16_t count;        /* REPLY: entries following (REQUEST: 0) */
    uint16_t entry_size;   /* REPLY: bytes per entry, >= sizeof(fovea_stream_entry) (REQUEST: 0) */
    uint16_t reserved16;
    uint32_t reserved;
} fovea_streams_body;

/* One stream of a STREAMS_REPLY (48 bytes in 1.1); entries are in id order. */
typedef struct fovea_stream_entry {
    char name[32];         /* NUL-terminated, as in fovea_stream_desc */
    uint32_t stream_id;
    uint32_t record_type;  /* fovea_record_type; may be one a client does not know */
    uint32_t record_size;  /* bytes of one record in the daemon's segment */
    uint32_t flags;        /* FOVEA_STREAM_ACTIVE while its producer runs */
} fovea_stream_entry;

/* Entries of this minor's size that a request of `request_len` datagram
 * bytes (header included) gets, and the request length that asks for
 * `entries` of them. */
#define FOVEA_STREAMS_FIT(request_len)                                                              \
    ((request_len) < sizeof(fovea_dgram_header) + sizeof(fovea_streams_body)                         \
         ? 0u                                                                                       \
         : (uint32_t)(((request_len) - sizeof(fovea_dgram_header) - sizeof(fovea_streams_body)) /   \
                      sizeof(fovea_stream_entry)))
#define FOVEA_STREAMS_REQUEST_LEN(entries) \
    (sizeof(fovea_dgram_header) + sizeof(fovea_streams_body) + (size_t)(entries) * sizeof(fovea_stream_entry))
/* Entries per full-size (FOVEA_DGRAM_MAX) request: 23. */
#define FOVEA_STREAMS_PER_DGRAM FOVEA_STREAMS_FIT(FOVEA_DGRAM_MAX)

typedef enum fovea_dgram_error {
    FOVEA_DGRAM_OK = 0,
    FOVEA_DGRAM_EBADSTREAM = 1,  /* mask names no known stream */
    FOVEA_DGRAM_ETOOMANY = 2,    /* subscriber table full */
    FOVEA_DGRAM_EBADREQUEST = 3  /* malformed body */
} fovea_dgram_error;

/* --------------------------------------------------------- layout pins */

#ifdef __cplusplus
#define FOVEA_STATIC_ASSERT(c, m) static_assert(c, m)
#else
#define FOVEA_STATIC_ASSERT(c, m) _Static_assert(c, m)
#endif

FOVEA_STATIC_ASSERT(sizeof(fovea_record_header) == 32, "record header");
FOVEA_STATIC_ASSERT(sizeof(fovea_eye) == 48, "eye");
FOVEA_STATIC_ASSERT(sizeof(fovea_gaze_sample) == 136, "gaze sample");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze_sample, eye) == 32, "gaze eye offset");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze_sample, source_seq) == 128, "gaze source_seq");
FOVEA_STATIC_ASSERT(sizeof(fovea_gaze3d) == 136, "gaze3d");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze3d, source_seq) == 128, "gaze3d source_seq");
FOVEA_STATIC_ASSERT(sizeof(fovea_head_pose) == 64, "head pose");
FOVEA_STATIC_ASSERT(sizeof(fovea_event) == 88, "event");
FOVEA_STATIC_ASSERT(offsetof(fovea_event, onset_ns) == 40, "event onset");
FOVEA_STATIC_ASSERT(sizeof(fovea_metrics) == 88, "metrics");
FOVEA_STATIC_ASSERT(sizeof(fovea_device_status) == 152, "device status");
FOVEA_STATIC_ASSERT(offsetof(fovea_device_status, name) == 64, "status name");
FOVEA_STATIC_ASSERT(sizeof(fovea_gaze_prediction) == 136, "gaze prediction");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze_prediction, x_px) == 56, "prediction x");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze_prediction, phase) == 108, "prediction phase");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze_prediction, profile_exp) == 120, "prediction profile");
FOVEA_STATIC_ASSERT(offsetof(fovea_gaze_prediction, source_seq) == 128, "prediction source_seq");
FOVEA_STATIC_ASSERT(sizeof(fovea_stream_desc) == 96, "stream desc");
FOVEA_STATIC_ASSERT(offsetof(fovea_stream_desc, write_seq) == 32, "write_seq");
FOVEA_STATIC_ASSERT(offsetof(fovea_stream_desc, notify) == 40, "notify");
FOVEA_STATIC_ASSERT(sizeof(fovea_shm_header) == 104 + 16 * 96, "shm header");
FOVEA_STATIC_ASSERT(offsetof(fovea_shm_header, minor_version) == 72, "minor version");
FOVEA_STATIC_ASSERT(offsetof(fovea_shm_header, stream_table_offset) == 80, "stream table");
FOVEA_STATIC_ASSERT(offsetof(fovea_shm_header, stream_desc_size) == 88, "stream desc size");
FOVEA_STATIC_ASSERT(offsetof(fovea_shm_header, streams) == 104, "streams offset");
FOVEA_STATIC_ASSERT(offsetof(fovea_shm_header, heartbeat_ns) == 40, "heartbeat");
FOVEA_STATIC_ASSERT(offsetof(fovea_shm_header, wait_flags) == 92, "wait flags");
FOVEA_STATIC_ASSERT(sizeof(fovea_wait_counts) == 32 + 4 * FOVEA_WAIT_SLOTS, "wait counts");
FOVEA_STATIC_ASSERT(sizeof(fovea_dgram_header) == 40, "dgram header");
FOVEA_STATIC_ASSERT(offsetof(fovea_dgram_header, kind) == 6, "dgram kind");
FOVEA_STATIC_ASSERT(sizeof(fovea_dgram_ext) == 8, "dgram ext");
FOVEA_STATIC_ASSERT(sizeof(fovea_subscribe_ext) == 8, "subscribe ext");
FOVEA_STATIC_ASSERT(sizeof(fovea_subscribe_body) == 24, "subscribe body");
FOVEA_STATIC_ASSERT(sizeof(fovea_ack_body) == 16, "ack body");
FOVEA_STATIC_ASSERT(sizeof(fovea_challenge_body) == 24, "challenge body");
FOVEA_STATIC_ASSERT(sizeof(fovea_cookie_body) == 16, "cookie body");

FOVEA_STATIC_ASSERT(sizeof(fovea_time_body) == 32, "time body");
FOVEA_STATIC_ASSERT(sizeof(fovea_streams_body) == 24, "streams body");
FOVEA_STATIC_ASSERT(sizeof(fovea_stream_entry) == 48, "stream entry");
FOVEA_STATIC_ASSERT(offsetof(fovea_stream_entry, stream_id) == 32, "stream entry id");

/* Record size by type; 0 for an unknown type. */
static inline uint32_t fovea_record_size(uint32_t type)
{
    switch (type) {
    case FOVEA_REC_GAZE:
    case FOVEA_REC_GAZE_FILTERED: return sizeof(fovea_gaze_sample);
    case FOVEA_REC_GAZE_3D: return sizeof(fovea_gaze3d);
    case FOVEA_REC_HEAD_POSE: return sizeof(fovea_head_pose);
    case FOVEA_REC_EVENT: return sizeof(fovea_event);
    case FOVEA_REC_METRICS: return sizeof(fovea_metrics);
    case FOVEA_REC_DEVICE_STATUS: return sizeof(fovea_device_status);
    case FOVEA_REC_GAZE_PREDICTION: return sizeof(fovea_gaze_prediction);
    case FOVEA_REC_SEAT_STATE: return FOVEA_SEAT_STATE_SIZE;
    case FOVEA_REC_HEAD_WORLD: return sizeof(fovea_head_pose);
    default: return 0;
    }
}

/* A 1.0 datagram header of the given kind, with magic and version set and
 * every other field zero (what 1.0 peers expect, byte for byte). */
static inline fovea_dgram_header fovea_dgram_header_make(uint8_t kind)
{
    fovea_dgram_header h;
    memset(&h, 0, sizeof h);
    h.magic = FOVEA_DGRAM_MAGIC;
    h.version = FOVEA_PROTOCOL_VERSION;
    h.kind = kind;
    return h;
}

/* The same in minor 1.1: header_words says where the body starts
 * (DATA: 6 words, the header and fovea_dgram_ext; others: 5). */
static inline fovea_dgram_header fovea_dgram_header_make_1_1(uint8_t kind)
{
    fovea_dgram_header h = fovea_dgram_header_make(kind);
    h.minor = 1;
    h.header_words = kind == FOVEA_DGRAM_DATA ? 6 : 5;
    return h;
}

/* Bytes of a datagram header as it says itself (0 words: 1.0, 40 bytes). */
static inline size_t fovea_dgram_header_size(const fovea_dgram_header *h)
{
    return h->header_words ? (size_t)h->header_words * 8u : sizeof(fovea_dgram_header);
}

/* Every stream of a segment: 1.0 segments have only the inline ones. */
static inline uint32_t fovea_shm_stream_total(const fovea_shm_header *h)
{
    return h->stream_total ? h->stream_total : h->stream_count;
}

/* Descriptor of stream id < fovea_shm_stream_total(h): inline for ids below
 * stream_count, else in the stream table. Only for a validated header
 * (fovea_check_header), whose table lies inside the mapping. */
static inline const fovea_stream_desc *fovea_shm_stream(const fovea_shm_header *h, uint32_t id)
{
    if (id < h->stream_count) return &h->streams[id];
    return (const fovea_stream_desc *)((const uint8_t *)h + h->stream_table_offset +
                                       (uint64_t)(id - h->stream_count) * h->stream_desc_size);
}

/* Record type carried by each classic stream (ids 0..6); 0 otherwise. */
static inline uint32_t fovea_stream_record_type(uint32_t stream_id)
{
    switch (stream_id) {
    case FOVEA_STREAM_GAZE: return FOVEA_REC_GAZE;
    case FOVEA_STREAM_GAZE_FILTERED: return FOVEA_REC_GAZE_FILTERED;
    case FOVEA_STREAM_GAZE_3D: return FOVEA_REC_GAZE_3D;
    case FOVEA_STREAM_HEAD_POSE: return FOVEA_REC_HEAD_POSE;
    case FOVEA_STREAM_EVENTS: return FOVEA_REC_EVENT;
    case FOVEA_STREAM_METRICS: return FOVEA_REC_METRICS;
    case FOVEA_STREAM_DEVICE_STATUS: return FOVEA_REC_DEVICE_STATUS;
    default: return 0;
    }
}

/* Name of each classic stream (ids 0..6); NULL otherwise. */
static inline const char *fovea_stream_classic_name(uint32_t stream_id)
{
    static const char *const names[FOVEA_STREAM_COUNT] = {"gaze", "gaze.filtered", "gaze.3d", "head",
                                                          "events", "metrics", "status"};
    return stream_id < FOVEA_STREAM_COUNT ? names[stream_id] : NULL;
}

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_PROTOCOL_H */

"""Constants of Fovea wire protocol 1.1, mirrored from protocol/fovea_protocol.h.

Names drop the C ``FOVEA_`` prefix: ``FOVEA_REC_GAZE`` is ``REC_GAZE``.
"""

PROTOCOL_VERSION = 1  # major: a change breaks every client
PROTOCOL_MINOR = 1  # minor: this client reads any minor of major 1 (docs/protocol.md section 8)

SHM_MAGIC = 0x4D48534145564F46  # "FOVEASHM" as a little-endian u64
DGRAM_MAGIC = 0x44564F46  # "FOVD" as a little-endian u32

TIME_NONE = -(2**63)  # INT64_MIN: unused int64 timestamp

# Record types (fovea_record_type).
REC_GAZE = 1
REC_GAZE_FILTERED = 2
REC_GAZE_3D = 3
REC_HEAD_POSE = 4
REC_EVENT = 5
REC_METRICS = 6
REC_DEVICE_STATUS = 7
REC_GAZE_PREDICTION = 8
REC_SEAT_STATE = 17  # protocol/fovea_seat.h
REC_HEAD_WORLD = 18  # fovea_head_pose in the room: "head.world"

# fovea_seat_state.flags
SEAT_ENABLED = 0x1
SEAT_HOMED = 0x2
SEAT_FAULT = 0x4
SEAT_LIMIT = 0x8
SEAT_WATCHDOG = 0x10
SEAT_ESTOP = 0x20
SEAT_CONTROLLED = 0x40
SEAT_MOVING = 0x80
SEAT_COMM_LOSS = 0x100

# The classic stream ids of protocol 1.0 (fovea_stream_id): in every segment.
STREAM_GAZE = 0
STREAM_GAZE_FILTERED = 1
STREAM_GAZE_3D = 2
STREAM_HEAD_POSE = 3
STREAM_EVENTS = 4
STREAM_METRICS = 5
STREAM_DEVICE_STATUS = 6
STREAM_COUNT = 7  # classic streams; others have ids >= 7 and are found by name
MAX_STREAMS = 16  # inline descriptors of the segment header
STREAM_NAME_MAX = 32  # with the NUL

# Classic stream names (daemon/segment.cpp classic_streams).
STREAM_NAMES = ("gaze", "gaze.filtered", "gaze.3d", "head", "events", "metrics", "status")

# Record type carried by each classic stream (fovea_stream_record_type).
STREAM_RECORD_TYPE = {
    STREAM_GAZE: REC_GAZE,
    STREAM_GAZE_FILTERED: REC_GAZE_FILTERED,
    STREAM_GAZE_3D: REC_GAZE_3D,
    STREAM_HEAD_POSE: REC_HEAD_POSE,
    STREAM_EVENTS: REC_EVENT,
    STREAM_METRICS: REC_METRICS,
    STREAM_DEVICE_STATUS: REC_DEVICE_STATUS,
}

# fovea_eye.valid bits
EYE_GAZE = 0x1
EYE_PUPIL = 0x2
EYE_POSITION = 0x4
EYE_DISTANCE = 0x8
EYE_RAW = 0x10
EYE_BLINK = 0x20
EYE_LEFT = 0
EYE_RIGHT = 1

# fovea_gaze3d h.flags
G3D_VALID = 0x1
G3D_DEPTH_FLAGGED = 0x2
G3D_WORLD = 0x4
G3D_MONOCULAR = 0x8

VERGENCE_SCREEN_DISPARITY = 1
VERGENCE_RAY_MIDPOINT = 2

# fovea_head_pose h.flags
POSE_POSITION = 0x1
POSE_ORIENTATION = 0x2
POSE_SEAT = 0x4  # head.world: the seat's attitude is composed in

EVENT_FIXATION = 1
EVENT_SACCADE = 2
EVENT_PSO = 3
EVENT_BLINK = 4
EVENT_PURSUIT = 5
PHASE_ONSET = 1
PHASE_OFFSET = 2

# fovea_gaze_prediction.phase / .valid
PRED_FIXATION = 1
PRED_PURSUIT = 2
PRED_SACCADE = 3
PRED_VALID = 0x1
PRED_LANDING = 0x2

# fovea_metrics.valid bits
MET_CONCENTRATION = 0x1
MET_FIXATION_RATE = 0x2
MET_FIXATION_MEAN = 0x4
MET_SACCADE_AMPLITUDE = 0x8
MET_DWELL = 0x10
MET_COEFFICIENT_K = 0x20
MET_IPA = 0x40
MET_LHIPA = 0x80
MET_PUPIL = 0x100

# fovea_device_state
DEV_ABSENT = 0
DEV_OPENING = 1
DEV_STREAMING = 2
DEV_LOST = 3
DEV_STOPPED = 4
DEV_ERROR = 5

# Capability bits (fovea_device_status.capabilities)
CAP_GAZE = 0x1
CAP_BINOCULAR = 0x2
CAP_PUPIL = 0x4
CAP_EYE_POSITION = 0x8
CAP_EYE_DISTANCE = 0x10
CAP_DEVICE_TIME = 0x20
CAP_HEAD_POSE = 0x40
CAP_RAW_MEASURE = 0x80
CAP_CALIBRATION = 0x100
CAP_ACTUATOR = 0x200

# Shared memory
SHM_STATE_STARTING = 0
SHM_STATE_RUNNING = 1
SHM_STATE_CLOSED = 2
STREAM_ACTIVE = 0x1
SHM_WAIT_COUNTED = 0x1  # fovea_shm_header.wait_flags: readers announce sleeps in the wait file
WAIT_FILE = "wait"
WAIT_MAGIC = 0x3154494157564F46  # "FOVWAIT1" as a little-endian u64
WAIT_SLOTS = 64
SLOT_HEADER_SIZE = 8  # fovea_slot_header: one u64 seqlock word

# UDP
DGRAM_MAX = 1200
UDP_DEFAULT_PORT = 4747
DGRAM_DATA = 1
DGRAM_SUBSCRIBE = 2
DGRAM_UNSUBSCRIBE = 3
DGRAM_ACK = 4
DGRAM_ERROR = 5
DGRAM_CHALLENGE = 6
DGRAM_SUBSCRIBE_COOKIE = 7
DGRAM_TIME_REQUEST = 8  # 1.1, client -> daemon: TIME_BODY with t0
DGRAM_TIME_REPLY = 9  # 1.1, daemon -> client: the body with t1, t2
DGRAM_STREAMS_REQUEST = 10  # 1.1, client -> daemon: STREAMS_BODY, then zero padding up to the reply it takes
DGRAM_STREAMS_REPLY = 11  # 1.1, daemon -> client: STREAMS_BODY, then `count` STREAM_ENTRY
CLOCK_DRIFT_MAX_PPM = 1000.0  # clock rates assumed to differ by less than 0.1 % (fovea.h)
DGRAM_OK = 0
DGRAM_EBADSTREAM = 1
DGRAM_ETOOMANY = 2
DGRAM_EBADREQUEST = 3

# Rendezvous names (protocol/fovea_names.h)
CONTROL_SOCKET = "control"
LOCK_FILE = "fovead.lock"

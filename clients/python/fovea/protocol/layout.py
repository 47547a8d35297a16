"""Record, shared-memory and datagram layouts of protocol 1.1.

Each C struct of protocol/fovea_protocol.h is declared once here as a list of
fields; from it come both a numpy structured dtype (for zero-copy batch views)
and a little-endian ``struct`` format (for the dict codec). Protocol v1 structs
have no implicit padding, so the packed ``struct`` format and the C-aligned
dtype must describe the same bytes: both are checked at import against the sizes
and offsets pinned by the header's static_asserts.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Dict, List, Tuple, Union

import numpy as np

from . import constants as C

_STRUCT_CHAR = {"u1": "B", "u2": "H", "u4": "I", "u8": "Q", "i8": "q", "f4": "f"}


@dataclass(frozen=True)
class Field:
    name: str
    kind: Union[str, "Layout"]  # "u2", "f4", "S32" (NUL-terminated chars) or a nested Layout
    shape: Tuple[int, ...] = ()

    @property
    def count(self) -> int:
        n = 1
        for s in self.shape:
            n *= s
        return n


@dataclass
class Layout:
    """One C struct: its fields, numpy dtype and packed struct format."""

    name: str
    fields: List[Field]
    dtype: np.dtype = field(init=False)
    fmt: str = field(init=False)
    size: int = field(init=False)

    def __post_init__(self) -> None:
        self.dtype = np.dtype(
            [(f.name, _np_kind(f.kind), f.shape) if f.shape else (f.name, _np_kind(f.kind)) for f in self.fields],
            align=True,
        )
        self.fmt = "<" + self._flat_fmt()
        self.size = struct.calcsize(self.fmt)
        if self.size != self.dtype.itemsize:
            raise AssertionError(f"{self.name}: struct size {self.size} != dtype size {self.dtype.itemsize}")

    def _flat_fmt(self) -> str:
        out = []
        for f in self.fields:
            if isinstance(f.kind, Layout):
                out.append(f.kind._flat_fmt() * f.count)
            elif f.kind.startswith("S"):
                out.append(f"{f.kind[1:]}s" * f.count)
            else:
                out.append(f"{f.count}{_STRUCT_CHAR[f.kind]}")
        return "".join(out)

    def offset(self, name: str) -> int:
        return self.dtype.fields[name][1]


def _np_kind(kind: Union[str, Layout]) -> Union[str, np.dtype]:
    if isinstance(kind, Layout):
        return kind.dtype
    return kind if kind.startswith("S") else "<" + kind


def _f(name: str, kind: Union[str, Layout], *shape: int) -> Field:
    return Field(name, kind, tuple(shape))


RECORD_HEADER = Layout("fovea_record_header", [
    _f("type", "u2"), _f("size", "u2"), _f("device_id", "u2"), _f("flags", "u2"),
    _f("seq", "u8"), _f("t_host_ns", "i8"), _f("t_device_ns", "i8"),
])

EYE = Layout("fovea_eye", [
    _f("x_norm", "f4"), _f("y_norm", "f4"), _f("x_px", "f4"), _f("y_px", "f4"),
    _f("pupil_mm", "f4"), _f("pos_mm", "f4", 3), _f("distance_mm", "f4"), _f("raw", "f4", 2),
    _f("valid", "u4"),
])

GAZE_SAMPLE = Layout("fovea_gaze_sample", [
    _f("h", RECORD_HEADER), _f("eye", EYE, 2), _f("source_seq", "u8"),
])

GAZE3D = Layout("fovea_gaze3d", [
    _f("h", RECORD_HEADER), _f("origin", "f4", 2, 3), _f("dir", "f4", 2, 3), _f("point", "f4", 3),
    _f("point_world", "f4", 3), _f("miss_m", "f4"), _f("depth_m", "f4"), _f("vergence_deg", "f4"),
    _f("quality", "f4"), _f("method", "u4"), _f("reserved", "u4"), _f("source_seq", "u8"),
])

HEAD_POSE = Layout("fovea_head_pose", [
    _f("h", RECORD_HEADER), _f("position_m", "f4", 3), _f("orientation", "f4", 4), _f("sensor", "u4"),
])

EVENT = Layout("fovea_event", [
    _f("h", RECORD_HEADER), _f("event_type", "u2"), _f("phase", "u2"), _f("eye", "u4"),
    _f("onset_ns", "i8"), _f("offset_ns", "i8"), _f("amplitude_deg", "f4"),
    _f("peak_velocity_dps", "f4"), _f("duration_ms", "f4"), _f("centroid_x_norm", "f4"),
    _f("centroid_y_norm", "f4"), _f("centroid_x_px", "f4"), _f("centroid_y_px", "f4"),
    _f("reserved", "u4"),
])

METRICS = Layout("fovea_metrics", [
    _f("h", RECORD_HEADER), _f("window_ns", "i8"), _f("concentration", "f4"),
    _f("fixation_rate_hz", "f4"), _f("fixation_mean_ms", "f4"), _f("saccade_amplitude_deg", "f4"),
    _f("dwell_ms", "f4"), _f("coefficient_k", "f4"), _f("ipa_hz", "f4"), _f("lhipa", "f4"),
    _f("pupil_mm", "f4"), _f("valid", "u4"), _f("reserved", "f4", 2),
])

DEVICE_STATUS = Layout("fovea_device_status", [
    _f("h", RECORD_HEADER), _f("state", "u4"), _f("capabilities", "u4"), _f("nominal_rate_hz", "f4"),
    _f("measured_rate_hz", "f4"), _f("lag_ns", "i8"), _f("error_code", "u4"), _f("reserved", "u4"),
    _f("name", "S32"), _f("message", "S56"),
])

GAZE_PREDICTION = Layout("fovea_gaze_prediction", [
    _f("h", RECORD_HEADER), _f("t0_ns", "i8"), _f("saccade_onset_ns", "i8"), _f("landing_ns", "i8"),
    _f("x_px", "f4"), _f("y_px", "f4"), _f("vx_px_s", "f4"), _f("vy_px_s", "f4"),
    _f("onset_x_px", "f4"), _f("onset_y_px", "f4"), _f("landing_x_px", "f4"), _f("landing_y_px", "f4"),
    _f("deg_per_px", "f4"), _f("confidence", "f4"), _f("error0_deg", "f4"), _f("error_rate_deg_s", "f4"),
    _f("max_horizon_ms", "f4"), _f("phase", "u1"), _f("eye", "u1"), _f("valid", "u2"),
    _f("screen_w_px", "f4"), _f("screen_h_px", "f4"), _f("profile_exp", "f4"), _f("reserved", "u4"),
    _f("source_seq", "u8"),
])

# protocol/fovea_seat.h: the motion seat's state (stream "seat.state").
SEAT_STATE = Layout("fovea_seat_state", [
    _f("h", RECORD_HEADER), _f("flags", "u4"), _f("fault_code", "u4"), _f("command_seq", "u8"),
    _f("pitch_deg", "f4"), _f("roll_deg", "f4"), _f("pitch_rate_dps", "f4"), _f("roll_rate_dps", "f4"),
    _f("cmd_pitch_deg", "f4"), _f("cmd_roll_deg", "f4"), _f("cmd_pitch_rate_dps", "f4"),
    _f("cmd_roll_rate_dps", "f4"),
])

STREAM_DESC = Layout("fovea_stream_desc", [
    _f("stream_id", "u4"), _f("record_type", "u4"), _f("record_size", "u4"), _f("slot_size", "u4"),
    _f("slot_count", "u4"), _f("flags", "u4"), _f("ring_offset", "u8"), _f("write_seq", "u8"),
    _f("notify", "u4"), _f("demand", "u4"), _f("name", "S32"), _f("reserved", "u8", 2),
])

SHM_HEADER = Layout("fovea_shm_header", [
    _f("magic", "u8"), _f("version", "u4"), _f("header_size", "u4"), _f("segment_size", "u8"),
    _f("generation", "u8"), _f("start_ns", "i8"), _f("heartbeat_ns", "i8"),
    _f("realtime_offset_ns", "i8"), _f("state", "u4"), _f("stream_count", "u4"),
    _f("notify_any", "u4"), _f("daemon_pid", "u4"),
    # 1.1 (zero in 1.0 segments)
    _f("minor_version", "u4"), _f("stream_total", "u4"), _f("stream_table_offset", "u8"),
    _f("stream_desc_size", "u4"), _f("wait_flags", "u4"), _f("reserved", "u8"),
    _f("streams", STREAM_DESC, C.MAX_STREAMS),
])

# The wait file (RUNTIME/wait): the one mapping readers write (§4.5).
WAIT_COUNTS = Layout("fovea_wait_counts", [
    _f("magic", "u8"), _f("generation", "u8"), _f("size", "u4"), _f("slots", "u4"), _f("any", "u4"),
    _f("reserved", "u4"), _f("waiters", "u4", C.WAIT_SLOTS),
])

# 1.0 had u16 version and u16 kind; 1.1 splits each into two bytes.
DGRAM_HEADER = Layout("fovea_dgram_header", [
    _f("magic", "u4"), _f("version", "u1"), _f("minor", "u1"), _f("kind", "u1"), _f("header_words", "u1"),
    _f("stream_id", "u4"), _f("record_size", "u2"), _f("count", "u2"), _f("generation", "u8"),
    _f("dgram_seq", "u8"), _f("first_seq", "u8"),
])

# 1.1: after the header of DATA datagrams of minor >= 1.
DGRAM_EXT = Layout("fovea_dgram_ext", [_f("record_type", "u4"), _f("reserved", "u4")])

SUBSCRIBE_BODY = Layout("fovea_subscribe_body", [
    _f("stream_mask", "u4"), _f("max_rate_hz", "u4"), _f("batch", "u4"), _f("lease_ms", "u4"),
    _f("client_nonce", "u8"),
])

# 1.1: after the SUBSCRIBE body of minor >= 1, then id_count u32 stream ids.
SUBSCRIBE_EXT = Layout("fovea_subscribe_ext", [_f("id_count", "u4"), _f("reserved", "u4")])

ACK_BODY = Layout("fovea_ack_body", [
    _f("client_nonce", "u8"), _f("lease_ms", "u4"), _f("status", "u4"),
])

# Return-routability (docs/protocol.md §5.1): CHALLENGE's body, and the cookie
# that starts a SUBSCRIBE_COOKIE's body (and a remote UNSUBSCRIBE's).
CHALLENGE_BODY = Layout("fovea_challenge_body", [
    _f("client_nonce", "u8"), _f("cookie", "u8"), _f("valid_ms", "u4"), _f("reserved", "u4"),
])
COOKIE_BODY = Layout("fovea_cookie_body", [_f("cookie", "u8"), _f("reserved", "u8")])

# TIME_REQUEST / TIME_REPLY body (clock sync, docs/protocol.md section 5.2).
TIME_BODY = Layout("fovea_time_body", [
    _f("client_nonce", "u8"), _f("t0_client_ns", "i8"), _f("t1_daemon_ns", "i8"), _f("t2_daemon_ns", "i8"),
])

# STREAMS_REQUEST / STREAMS_REPLY body and the reply's entries (the stream
# table over UDP, docs/protocol.md section 5.3): entries start right after the
# body, entry_size apart (a later minor may lengthen them, not the body).
STREAMS_BODY = Layout("fovea_streams_body", [
    _f("client_nonce", "u8"), _f("first", "u4"), _f("total", "u2"), _f("count", "u2"),
    _f("entry_size", "u2"), _f("reserved16", "u2"), _f("reserved", "u4"),
])
STREAM_ENTRY = Layout("fovea_stream_entry", [
    _f("name", "S32"), _f("stream_id", "u4"), _f("record_type", "u4"), _f("record_size", "u4"), _f("flags", "u4"),
])

# Layout of each record type (fovea_record_size's table).
RECORD_LAYOUTS: Dict[int, Layout] = {
    C.REC_GAZE: GAZE_SAMPLE,
    C.REC_GAZE_FILTERED: GAZE_SAMPLE,
    C.REC_GAZE_3D: GAZE3D,
    C.REC_HEAD_POSE: HEAD_POSE,
    C.REC_HEAD_WORLD: HEAD_POSE,
    C.REC_EVENT: EVENT,
    C.REC_METRICS: METRICS,
    C.REC_DEVICE_STATUS: DEVICE_STATUS,
    C.REC_GAZE_PREDICTION: GAZE_PREDICTION,
    C.REC_SEAT_STATE: SEAT_STATE,
}

# numpy dtypes under the names users reach for.
record_header_dtype = RECORD_HEADER.dtype
eye_dtype = EYE.dtype
gaze_sample_dtype = GAZE_SAMPLE.dtype
gaze3d_dtype = GAZE3D.dtype
head_pose_dtype = HEAD_POSE.dtype
event_dtype = EVENT.dtype
metrics_dtype = METRICS.dtype
device_status_dtype = DEVICE_STATUS.dtype
gaze_prediction_dtype = GAZE_PREDICTION.dtype
seat_state_dtype = SEAT_STATE.dtype
stream_desc_dtype = STREAM_DESC.dtype
shm_header_dtype = SHM_HEADER.dtype
dgram_header_dtype = DGRAM_HEADER.dtype
subscribe_body_dtype = SUBSCRIBE_BODY.dtype
ack_body_dtype = ACK_BODY.dtype
DGRAM_HEADER_1_1 = DGRAM_HEADER.size + DGRAM_EXT.size


def dgram_header_size(h: dict) -> int:
    """Bytes of a datagram header as it says itself (header_words 0: 1.0, 40 bytes)."""
    return h["header_words"] * 8 if h["header_words"] else DGRAM_HEADER.size


def record_size(record_type: int) -> int:
    """Bytes of a record of record_type; 0 for an unknown type (fovea_record_size)."""
    lay = RECORD_LAYOUTS.get(record_type)
    return lay.size if lay else 0


def stream_record_type(stream_id: int) -> int:
    """Record type of classic stream stream_id; 0 otherwise (fovea_stream_record_type)."""
    return C.STREAM_RECORD_TYPE.get(stream_id, 0)


def streams_fit(request_len: int) -> int:
    """FOVEA_STREAMS_FIT: entries a STREAMS_REQUEST of request_len datagram bytes gets at most."""
    fixed = DGRAM_HEADER.size + STREAMS_BODY.size
    return 0 if request_len < fixed else (request_len - fixed) // STREAM_ENTRY.size


def streams_request_len(entries: int) -> int:
    """FOVEA_STREAMS_REQUEST_LEN: the request length that asks for `entries` entries."""
    return DGRAM_HEADER.size + STREAMS_BODY.size + entries * STREAM_ENTRY.size


STREAMS_PER_DGRAM = streams_fit(C.DGRAM_MAX)  # FOVEA_STREAMS_PER_DGRAM: 23


def udp_max_records(rec_size: int) -> int:
    """FOVEA_UDP_MAX_RECORDS: records of rec_size bytes that fit in one datagram."""
    return (C.DGRAM_MAX - DGRAM_HEADER.size) // rec_size


# The static_asserts at the bottom of fovea_protocol.h, checked against both
# the dtypes and the struct formats: a layout drift fails at import.
_PINNED_SIZES = [
    (RECORD_HEADER, 32), (EYE, 48), (GAZE_SAMPLE, 136), (GAZE3D, 136), (HEAD_POSE, 64), (EVENT, 88),
    (METRICS, 88), (DEVICE_STATUS, 152), (GAZE_PREDICTION, 136), (SEAT_STATE, 80), (STREAM_DESC, 96), (SHM_HEADER, 104 + 16 * 96),
    (DGRAM_HEADER, 40), (SUBSCRIBE_BODY, 24), (ACK_BODY, 16), (DGRAM_EXT, 8), (SUBSCRIBE_EXT, 8),
    (CHALLENGE_BODY, 24), (COOKIE_BODY, 16), (TIME_BODY, 32), (STREAMS_BODY, 24), (STREAM_ENTRY, 48),
]
_PINNED_OFFSETS = [
    (GAZE_SAMPLE, "eye", 32), (GAZE_SAMPLE, "source_seq", 128), (GAZE3D, "source_seq", 128),
    (EVENT, "onset_ns", 40), (DEVICE_STATUS, "name", 64), (STREAM_DESC, "write_seq", 32),
    (STREAM_DESC, "notify", 40), (GAZE_PREDICTION, "x_px", 56), (GAZE_PREDICTION, "phase", 108),
    (GAZE_PREDICTION, "profile_exp", 120), (GAZE_PREDICTION, "source_seq", 128),
    (SEAT_STATE, "command_seq", 40), (SEAT_STATE, "cmd_roll_rate_dps", 76),
    (SHM_HEADER, "streams", 104), (SHM_HEADER, "heartbeat_ns", 40),
    (SHM_HEADER, "minor_version", 72), (SHM_HEADER, "stream_table_offset", 80),
    (SHM_HEADER, "stream_desc_size", 88), (DGRAM_HEADER, "kind", 6), (STREAM_ENTRY, "stream_id", 32),
]


def _check_pins() -> None:
    for lay, size in _PINNED_SIZES:
        if lay.dtype.itemsize != size or lay.size != size:
            raise AssertionError(
                f"{lay.name}: dtype {lay.dtype.itemsize} / struct {lay.size} bytes, protocol pins {size}")
    for lay, name, off in _PINNED_OFFSETS:
        if lay.offset(name) != off:
            raise AssertionError(f"{lay.name}.{name} at offset {lay.offset(name)}, protocol pins {off}")


_check_pins()

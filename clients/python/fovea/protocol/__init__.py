"""Fovea wire protocol 1.1: constants, numpy dtypes, struct codec.

Everything in protocol/fovea_protocol.h has a counterpart here: constants by
their C name without the FOVEA_ prefix, each struct as a Layout (``GAZE_SAMPLE``,
``SHM_HEADER``, ...) with a numpy ``dtype`` and a ``struct`` format, and dict
decode/encode functions. Layout sizes and offsets are checked at import.
"""

from .constants import *  # noqa: F401,F403
from .layout import (ACK_BODY, CHALLENGE_BODY, COOKIE_BODY, DEVICE_STATUS, DGRAM_EXT, DGRAM_HEADER, DGRAM_HEADER_1_1, EVENT, EYE,  # noqa: F401
                     GAZE3D, GAZE_SAMPLE, HEAD_POSE, METRICS, RECORD_HEADER, RECORD_LAYOUTS, SEAT_STATE, SHM_HEADER,
                     STREAM_DESC, STREAM_ENTRY, STREAMS_BODY, STREAMS_PER_DGRAM, SUBSCRIBE_BODY, SUBSCRIBE_EXT,
                     TIME_BODY, WAIT_COUNTS, Field, Layout, ack_body_dtype, dgram_header_size, device_status_dtype,
                     dgram_header_dtype, eye_dtype, event_dtype, gaze3d_dtype, gaze_sample_dtype,
                     head_pose_dtype, metrics_dtype, record_header_dtype, record_size, seat_state_dtype, shm_header_dtype,
                     stream_desc_dtype, stream_record_type, streams_fit, streams_request_len, subscribe_body_dtype,
                     udp_max_records)
from .codec import (decode, decode_datagram, decode_record, decode_shm_header,  # noqa: F401
                    decode_stream_desc, encode, encode_datagram, encode_record, encode_shm_header,
                    encode_stream_desc, record_layout)
from .flat import from_flat, known_names, to_flat  # noqa: F401

import numpy as _np

from ..errors import ProtocolError


def record_dtype(record_type: int, size: int = 0):
    """numpy dtype of record_type; for a type this client does not know, its
    header then opaque bytes up to size (the stream's record size)."""
    lay = RECORD_LAYOUTS.get(record_type)
    if lay is not None:
        return lay.dtype
    if size < RECORD_HEADER.size:
        raise ProtocolError(f"record type {record_type} unknown and its size {size} holds no record header")
    return _np.dtype([("h", RECORD_HEADER.dtype), ("data", _np.void, size - RECORD_HEADER.size)], align=True)


def to_dict(records):
    """A numpy record (structured scalar) as a dict; a batch (array) as a list of dicts."""
    raw = records.tobytes()
    if getattr(records, "ndim", 0) == 0:
        return decode_record(raw)
    size = records.dtype.itemsize
    return [decode_record(raw, i * size) for i in range(len(records))]

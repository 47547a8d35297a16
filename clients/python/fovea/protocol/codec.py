"""struct-based decode/encode of every protocol v1 layout to and from dicts.

Nested structs become dicts, fixed arrays become (nested) lists, char arrays
become str (bytes up to the first NUL, decoded as UTF-8 with replacement).
decode(encode(d)) == d, and encode(decode(b)) == b for any b whose char arrays
are zero after their NUL and whose NaNs are quiet (what the daemon writes).
This path allocates per field: use the numpy dtypes for bulk data.
"""

from __future__ import annotations

import struct
from typing import Any, Dict, Iterator, List

from . import constants as C
from .layout import (ACK_BODY, DGRAM_HEADER, RECORD_HEADER, RECORD_LAYOUTS, SHM_HEADER,
                     STREAM_DESC, SUBSCRIBE_BODY, Field, Layout)

from ..errors import ProtocolError

_STRUCTS: Dict[str, struct.Struct] = {}


def _struct(lay: Layout) -> struct.Struct:
    s = _STRUCTS.get(lay.name)
    if s is None:
        s = _STRUCTS[lay.name] = struct.Struct(lay.fmt)
    return s


def _shape(values: Iterator[Any], shape: tuple, one: Any) -> Any:
    if not shape:
        return one(values)
    return [_shape(values, shape[1:], one) for _ in range(shape[0])]


def _build(lay: Layout, values: Iterator[Any]) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for f in lay.fields:
        if isinstance(f.kind, Layout):
            sub = f.kind
            out[f.name] = _shape(values, f.shape, lambda v, sub=sub: _build(sub, v))
        elif f.kind.startswith("S"):
            out[f.name] = _shape(values, f.shape, lambda v: next(v).split(b"\0", 1)[0].decode("utf-8", "replace"))
        else:
            out[f.name] = _shape(values, f.shape, next)
    return out


def _flatten(lay: Layout, d: Dict[str, Any], out: List[Any], where: str) -> None:
    for f in lay.fields:
        if f.name not in d:
            raise ProtocolError(f"{where}{f.name}: missing field")
        _flatten_value(f, d[f.name], f.shape, out, f"{where}{f.name}")


def _flatten_value(f: Field, v: Any, shape: tuple, out: List[Any], where: str) -> None:
    if shape:
        if not isinstance(v, (list, tuple)) or len(v) != shape[0]:
            raise ProtocolError(f"{where}: expected a list of {shape[0]}")
        for i, e in enumerate(v):
            _flatten_value(f, e, shape[1:], out, f"{where}[{i}]")
    elif isinstance(f.kind, Layout):
        _flatten(f.kind, v, out, where + ".")
    elif f.kind.startswith("S"):
        raw = v.encode("utf-8") if isinstance(v, str) else bytes(v)
        if len(raw) >= int(f.kind[1:]):
            raise ProtocolError(f"{where}: {len(raw)} bytes do not fit {f.kind[1:]} with the NUL")
        out.append(raw)
    else:
        out.append(v)


def decode(lay: Layout, data, offset: int = 0) -> Dict[str, Any]:
    """Decodes one lay struct at data[offset:] into a dict."""
    s = _struct(lay)
    if len(data) - offset < s.size:
        raise ProtocolError(f"{lay.name}: need {s.size} bytes, have {len(data) - offset}")
    return _build(lay, iter(s.unpack_from(data, offset)))


def encode(lay: Layout, d: Dict[str, Any]) -> bytes:
    """Encodes a dict shaped like decode()'s output into lay's bytes."""
    flat: List[Any] = []
    _flatten(lay, d, flat, lay.name + ".")
    try:
        return _struct(lay).pack(*flat)
    except struct.error as e:
        raise ProtocolError(f"{lay.name}: {e}") from None


def record_layout(record_type: int) -> Layout:
    lay = RECORD_LAYOUTS.get(record_type)
    if lay is None:
        raise ProtocolError(f"unknown record type {record_type}")
    return lay


def decode_record(data, offset: int = 0) -> Dict[str, Any]:
    """Decodes one record, choosing its layout by the header's type and checking its size."""
    h = decode(RECORD_HEADER, data, offset)
    lay = record_layout(h["type"])
    if h["size"] != lay.size:
        raise ProtocolError(f"record type {h['type']} says size {h['size']}, protocol v1 has {lay.size}")
    return decode(lay, data, offset)


def encode_record(d: Dict[str, Any]) -> bytes:
    return encode(record_layout(d["h"]["type"]), d)


def decode_shm_header(data) -> Dict[str, Any]:
    return decode(SHM_HEADER, data)


def encode_shm_header(d: Dict[str, Any]) -> bytes:
    return encode(SHM_HEADER, d)


def decode_stream_desc(data, offset: int = 0) -> Dict[str, Any]:
    return decode(STREAM_DESC, data, offset)


def encode_stream_desc(d: Dict[str, Any]) -> bytes:
    return encode(STREAM_DESC, d)


def decode_datagram(data) -> Dict[str, Any]:
    """Decodes a whole datagram: {"header": {...}} plus "records" (DATA),
    "subscribe" (SUBSCRIBE) or "ack" (ACK / ERROR). Checks magic, version and
    that the length matches what the header announces."""
    h = decode(DGRAM_HEADER, data)
    if h["magic"] != C.DGRAM_MAGIC:
        raise ProtocolError(f"datagram magic {h['magic']:#010x} is not FOVD")
    if h["version"] != C.PROTOCOL_VERSION:
        raise ProtocolError(f"datagram protocol version {h['version']}, this client speaks {C.PROTOCOL_VERSION}")
    n = len(data) - DGRAM_HEADER.size
    kind = h["kind"]
    out: Dict[str, Any] = {"header": h}
    if kind == C.DGRAM_DATA:
        rtype = C.STREAM_RECORD_TYPE.get(h["stream_id"])
        if rtype is None:
            raise ProtocolError(f"datagram for unknown stream {h['stream_id']}")
        lay = RECORD_LAYOUTS[rtype]
        if h["record_size"] != lay.size or h["count"] == 0 or n != h["count"] * lay.size:
            raise ProtocolError(f"datagram of {len(data)} bytes does not hold {h['count']} records of "
                                f"{h['record_size']} (stream {h['stream_id']} records are {lay.size})")
        out["records"] = [decode(lay, data, DGRAM_HEADER.size + i * lay.size) for i in range(h["count"])]
    elif kind == C.DGRAM_SUBSCRIBE:
        if n != SUBSCRIBE_BODY.size:
            raise ProtocolError(f"SUBSCRIBE body is {n} bytes, protocol v1 has {SUBSCRIBE_BODY.size}")
        out["subscribe"] = decode(SUBSCRIBE_BODY, data, DGRAM_HEADER.size)
    elif kind in (C.DGRAM_ACK, C.DGRAM_ERROR):
        if n != ACK_BODY.size:
            raise ProtocolError(f"ACK/ERROR body is {n} bytes, protocol v1 has {ACK_BODY.size}")
        out["ack"] = decode(ACK_BODY, data, DGRAM_HEADER.size)
    elif kind == C.DGRAM_UNSUBSCRIBE:
        if n != 0:
            raise ProtocolError(f"UNSUBSCRIBE carries {n} body bytes, protocol v1 has none")
    else:
        raise ProtocolError(f"unknown datagram kind {kind}")
    return out


def encode_datagram(d: Dict[str, Any]) -> bytes:
    """Inverse of decode_datagram."""
    h = d["header"]
    out = [encode(DGRAM_HEADER, h)]
    if "records" in d:
        lay = record_layout(C.STREAM_RECORD_TYPE.get(h["stream_id"], 0))
        out += [encode(lay, r) for r in d["records"]]
    elif "subscribe" in d:
        out.append(encode(SUBSCRIBE_BODY, d["subscribe"]))
    elif "ack" in d:
        out.append(encode(ACK_BODY, d["ack"]))
    return b"".join(out)

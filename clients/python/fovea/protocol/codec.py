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
from .layout import (ACK_BODY, CHALLENGE_BODY, COOKIE_BODY, DGRAM_EXT, DGRAM_HEADER, RECORD_HEADER, RECORD_LAYOUTS, SHM_HEADER,
                     STREAM_DESC, STREAM_ENTRY, STREAMS_BODY, SUBSCRIBE_BODY, SUBSCRIBE_EXT, TIME_BODY, Field, Layout,
                     dgram_header_size)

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
    """Decodes one record, choosing its layout by the header's type; a record
    longer than this client knows (a later minor's) decodes its known prefix."""
    h = decode(RECORD_HEADER, data, offset)
    lay = record_layout(h["type"])
    if h["size"] < lay.size or h["size"] > len(data) - offset:
        raise ProtocolError(f"record type {h['type']} says size {h['size']} in {len(data) - offset} bytes, "
                            f"protocol 1.{C.PROTOCOL_MINOR} has {lay.size}")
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


def _subscription(data, at: int, minor: int, what: str):
    """The SUBSCRIBE body at data[at:] to the datagram's end (a SUBSCRIBE_COOKIE's
    after its cookie): exactly fovea_subscribe_body in 1.0; from 1.1 on, at
    least that and fovea_subscribe_ext, then id_count stream ids (later minors
    may append after them). Returns the body and the ids."""
    n = len(data) - at
    if n != SUBSCRIBE_BODY.size if minor == 0 else n < SUBSCRIBE_BODY.size:
        raise ProtocolError(f"{what} body is {n} bytes, protocol 1.{minor} has {SUBSCRIBE_BODY.size}")
    sub = decode(SUBSCRIBE_BODY, data, at)
    if minor == 0:
        return sub, []
    if n < SUBSCRIBE_BODY.size + SUBSCRIBE_EXT.size:
        raise ProtocolError(f"1.{minor} {what} body is {n} bytes")
    cnt = decode(SUBSCRIBE_EXT, data, at + SUBSCRIBE_BODY.size)["id_count"]
    at += SUBSCRIBE_BODY.size + SUBSCRIBE_EXT.size
    if cnt > (len(data) - at) // 4:
        raise ProtocolError(f"{what} lists {cnt} stream ids in {n} bytes")
    return sub, list(struct.unpack_from(f"<{cnt}I", data, at))


def decode_datagram(data) -> Dict[str, Any]:
    """Decodes a whole datagram of any minor of major 1: {"header": {...}} plus
    "ext" (1.1 DATA), "records" (DATA; None for a record type this client does
    not know; each the known prefix of a longer record), "subscribe" and
    "stream_ids" (SUBSCRIBE; SUBSCRIBE_COOKIE after its "cookie"), "ack" (ACK /
    ERROR), "challenge" (CHALLENGE), "time" (TIME_*) or "streams"
    (STREAMS_*: the body; "padding", the request's zero bytes after it; "entries",
    the reply's stream entries). Checks magic, major
    version, the header's own size and that the length matches the header."""
    h = decode(DGRAM_HEADER, data)
    if h["magic"] != C.DGRAM_MAGIC:
        raise ProtocolError(f"datagram magic {h['magic']:#010x} is not FOVD")
    if h["version"] != C.PROTOCOL_VERSION:
        raise ProtocolError(f"datagram protocol version {h['version']}, this client speaks {C.PROTOCOL_VERSION}")
    minor = h["minor"]
    if minor == 0 and h["header_words"]:
        raise ProtocolError(f"1.0 datagram with header_words {h['header_words']}")
    hsize = dgram_header_size(h)
    if hsize < DGRAM_HEADER.size or hsize > len(data):
        raise ProtocolError(f"datagram header of {hsize} bytes in a {len(data)}-byte datagram")
    n = len(data) - hsize
    kind = h["kind"]
    out: Dict[str, Any] = {"header": h}

    def body(lay: Layout, what: str) -> Dict[str, Any]:
        if n != lay.size if minor == 0 else n < lay.size:  # later minors may append
            raise ProtocolError(f"{what} body is {n} bytes, protocol 1.{minor} has {lay.size}")
        return decode(lay, data, hsize)

    if kind == C.DGRAM_DATA:
        if minor == 0:
            rtype = C.STREAM_RECORD_TYPE.get(h["stream_id"])
            if rtype is None:
                raise ProtocolError(f"datagram for unknown stream {h['stream_id']} (1.0 has ids 0..6)")
        else:
            if hsize < DGRAM_HEADER.size + DGRAM_EXT.size:
                raise ProtocolError(f"1.{minor} data datagram with a {hsize}-byte header")
            out["ext"] = decode(DGRAM_EXT, data, DGRAM_HEADER.size)
            rtype = out["ext"]["record_type"]
        lay = RECORD_LAYOUTS.get(rtype)
        rsize = h["record_size"]
        # 1.0 records have exactly their size; a later minor's may be longer.
        short = rsize < (lay.size if lay else RECORD_HEADER.size) or (minor == 0 and rsize != lay.size)
        if short or h["count"] == 0 or n != h["count"] * rsize:
            raise ProtocolError(f"datagram of {len(data)} bytes does not hold {h['count']} records of {rsize} "
                                f"(stream {h['stream_id']} records are {lay.size if lay else 'of unknown type ' + str(rtype)})")
        out["records"] = None if lay is None else [decode(lay, data, hsize + i * rsize) for i in range(h["count"])]
    elif kind == C.DGRAM_SUBSCRIBE:
        out["subscribe"], out["stream_ids"] = _subscription(data, hsize, minor, "SUBSCRIBE")
    elif kind in (C.DGRAM_ACK, C.DGRAM_ERROR):
        out["ack"] = body(ACK_BODY, "ACK/ERROR")
    elif kind == C.DGRAM_CHALLENGE:
        out["challenge"] = body(CHALLENGE_BODY, "CHALLENGE")
    elif kind == C.DGRAM_SUBSCRIBE_COOKIE:  # the cookie, then the body a SUBSCRIBE of this minor carries
        if n < COOKIE_BODY.size:
            raise ProtocolError(f"SUBSCRIBE_COOKIE body is {n} bytes (needs {COOKIE_BODY.size} for the cookie)")
        out["cookie"] = decode(COOKIE_BODY, data, hsize)
        out["subscribe"], out["stream_ids"] = _subscription(data, hsize + COOKIE_BODY.size, minor,
                                                            "SUBSCRIBE_COOKIE")
    elif kind in (C.DGRAM_TIME_REQUEST, C.DGRAM_TIME_REPLY):
        if minor == 0:
            raise ProtocolError(f"1.0 datagram of kind {kind} (a 1.1 kind)")
        out["time"] = body(TIME_BODY, "TIME")
    elif kind in (C.DGRAM_STREAMS_REQUEST, C.DGRAM_STREAMS_REPLY):
        if minor == 0:
            raise ProtocolError(f"1.0 datagram of kind {kind} (a 1.1 kind)")
        out["streams"] = b = body(STREAMS_BODY, "STREAMS")
        rest = n - STREAMS_BODY.size
        if kind == C.DGRAM_STREAMS_REQUEST:
            out["padding"] = rest
        else:  # entries of a later minor may be longer: their known prefix is decoded
            step = b["entry_size"]
            if step < STREAM_ENTRY.size:
                raise ProtocolError(f"STREAMS_REPLY entry_size {step}, protocol 1.{C.PROTOCOL_MINOR} has "
                                    f"{STREAM_ENTRY.size}")
            if rest < b["count"] * step:
                raise ProtocolError(f"STREAMS_REPLY says {b['count']} entries of {step} bytes "
                                    f"but {rest} bytes follow its body")
            at = hsize + STREAMS_BODY.size
            out["entries"] = [decode(STREAM_ENTRY, data, at + i * step) for i in range(b["count"])]
    elif kind == C.DGRAM_UNSUBSCRIBE:
        if n != 0 and minor == 0:
            raise ProtocolError(f"UNSUBSCRIBE carries {n} body bytes, protocol 1.0 has none")
        if n >= COOKIE_BODY.size:  # 1.1 from another host: the cookie that proves the address (section 5.1)
            out["cookie"] = decode(COOKIE_BODY, data, hsize)
    else:
        raise ProtocolError(f"unknown datagram kind {kind}")
    return out


def encode_datagram(d: Dict[str, Any]) -> bytes:
    """Inverse of decode_datagram for datagrams of this client's minors (the
    header as given; 1.1 DATA takes "ext", 1.1 SUBSCRIBE and SUBSCRIBE_COOKIE
    "stream_ids")."""
    h = d["header"]
    out = [encode(DGRAM_HEADER, h)]
    if "ext" in d:
        out.append(encode(DGRAM_EXT, d["ext"]))
    if "records" in d:
        rtype = d["ext"]["record_type"] if "ext" in d else C.STREAM_RECORD_TYPE.get(h["stream_id"], 0)
        lay = record_layout(rtype)
        out += [encode(lay, r) for r in d["records"]]
    elif "subscribe" in d:
        if "cookie" in d:  # SUBSCRIBE_COOKIE
            out.append(encode(COOKIE_BODY, d["cookie"]))
        out.append(encode(SUBSCRIBE_BODY, d["subscribe"]))
        if h.get("minor", 0) > 0:
            ids = d.get("stream_ids", [])
            out.append(encode(SUBSCRIBE_EXT, {"id_count": len(ids), "reserved": 0}))
            out.append(struct.pack(f"<{len(ids)}I", *ids))
    elif "ack" in d:
        out.append(encode(ACK_BODY, d["ack"]))
    elif "challenge" in d:
        out.append(encode(CHALLENGE_BODY, d["challenge"]))
    elif "cookie" in d:  # a 1.1 UNSUBSCRIBE from another host
        out.append(encode(COOKIE_BODY, d["cookie"]))
    elif "time" in d:
        out.append(encode(TIME_BODY, d["time"]))
    elif "streams" in d:  # STREAMS_REQUEST: body and zero padding; STREAMS_REPLY: body and entries
        out.append(encode(STREAMS_BODY, d["streams"]))
        pad = bytes(max(0, d["streams"]["entry_size"] - STREAM_ENTRY.size))
        out += [encode(STREAM_ENTRY, e) + pad for e in d.get("entries", ())]
        out.append(bytes(d.get("padding", 0)))
    return b"".join(out)

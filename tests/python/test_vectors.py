"""fovea.protocol against the binary vectors in protocol/vectors (written by
the C generator tests/protocol/make_vectors.cpp through offsetof tables):
every .bin decodes to its .json values, re-encodes to the same bytes, and the
JSON values alone encode to the same bytes."""

import json
import math
import pathlib

import pytest

import fovea.protocol as P
from fovea import ProtocolError

VECTORS = pathlib.Path(__file__).resolve().parents[2] / "protocol" / "vectors"
BINS = sorted(VECTORS.glob("*.bin"))


def load(path):
    spec = json.loads(path.with_suffix(".json").read_text())
    data = path.read_bytes()
    assert len(data) == spec["size"], f"{path.name}: {len(data)} bytes, json says {spec['size']}"
    return spec, data


def same(a, b):
    if a == "nan" or b == "nan":
        return a == b
    if isinstance(a, float) or isinstance(b, float):
        return float(a) == float(b)
    return a == b


def check_fields(lay, flat_decoded, flat_json, where):
    unknown = set(flat_json) - set(flat_decoded)
    assert not unknown, f"{where}: json names fields {sorted(unknown)} that {lay.name} does not have"
    for name, want in flat_json.items():
        assert same(flat_decoded[name], want), f"{where}: {name} = {flat_decoded[name]!r}, json {want!r}"
    # Fields the JSON leaves out (reserved words, unused descriptors) are zero.
    for name, got in flat_decoded.items():
        if name not in flat_json:
            assert got in (0, 0.0, ""), f"{where}: {name} = {got!r} but the json omits it (expected zero)"


def test_vectors_present():
    assert BINS, f"no protocol vectors in {VECTORS}"
    for b in BINS:
        assert b.with_suffix(".json").exists(), f"{b.name} has no .json"
    kinds = {json.loads(b.with_suffix(".json").read_text())["layout"] for b in BINS}
    assert kinds == {"record", "shm_header", "datagram"}, kinds
    types = {json.loads(b.with_suffix(".json").read_text()).get("record_type") for b in BINS}
    assert set(P.RECORD_LAYOUTS) <= types, f"record types without a vector: {set(P.RECORD_LAYOUTS) - types}"
    headers = [json.loads(b.with_suffix(".json").read_text()).get("header") for b in BINS]
    seen = {(h.get("minor", 0), h["kind"]) for h in headers if h}
    want = {(0, P.DGRAM_DATA), (0, P.DGRAM_SUBSCRIBE), (0, P.DGRAM_ACK)} | {
        (1, k) for k in (P.DGRAM_DATA, P.DGRAM_SUBSCRIBE, P.DGRAM_CHALLENGE, P.DGRAM_SUBSCRIBE_COOKIE,
                         P.DGRAM_TIME_REQUEST, P.DGRAM_TIME_REPLY, P.DGRAM_STREAMS_REQUEST, P.DGRAM_STREAMS_REPLY,
                         P.DGRAM_UNSUBSCRIBE, P.DGRAM_ERROR)}
    assert want <= seen, f"datagrams (minor, kind) without a vector: {sorted(want - seen)}"


# decode_datagram's key and layout for the JSON's "body", by datagram kind.
BODY_OF_KIND = {
    P.DGRAM_SUBSCRIBE: ("subscribe", P.SUBSCRIBE_BODY),
    P.DGRAM_SUBSCRIBE_COOKIE: ("subscribe", P.SUBSCRIBE_BODY),
    P.DGRAM_ACK: ("ack", P.ACK_BODY),
    P.DGRAM_ERROR: ("ack", P.ACK_BODY),
    P.DGRAM_CHALLENGE: ("challenge", P.CHALLENGE_BODY),
    P.DGRAM_TIME_REQUEST: ("time", P.TIME_BODY),
    P.DGRAM_TIME_REPLY: ("time", P.TIME_BODY),
    P.DGRAM_STREAMS_REQUEST: ("streams", P.STREAMS_BODY),
    P.DGRAM_STREAMS_REPLY: ("streams", P.STREAMS_BODY),
}
# The other keys a datagram vector's JSON may hold: decoded key and layout.
PARTS = {"ext": P.DGRAM_EXT, "cookie": P.COOKIE_BODY}


def check_datagram(spec, data, where):
    """Every part of the JSON against decode_datagram's dict; returns the dict
    built from the JSON alone, for encode_datagram."""
    known = {"description", "layout", "size", "header", "records", "body", "stream_ids", "padding", "entries"}
    assert set(spec) <= known | set(PARTS), f"{where}: json keys {sorted(set(spec) - known - set(PARTS))} not known"
    d = P.decode_datagram(data)
    kind = spec["header"]["kind"]
    check_fields(P.DGRAM_HEADER, P.to_flat(P.DGRAM_HEADER, d["header"]), spec["header"], where + " header")
    built = {"header": P.from_flat(P.DGRAM_HEADER, spec["header"])}
    for key, lay in PARTS.items():
        assert (key in spec) == (key in d), f"{where}: {key} in json {key in spec}, decoded {key in d}"
        if key in spec:
            check_fields(lay, P.to_flat(lay, d[key]), spec[key], f"{where} {key}")
            built[key] = P.from_flat(lay, spec[key])
    if "records" in spec:
        rtype = spec["ext"]["record_type"] if "ext" in spec else P.stream_record_type(spec["header"]["stream_id"])
        lay = P.record_layout(rtype)
        assert len(d["records"]) == len(spec["records"]) == spec["header"]["count"]
        for i, (r, want) in enumerate(zip(d["records"], spec["records"])):
            check_fields(lay, P.to_flat(lay, r), want, f"{where} record {i}")
        built["records"] = [P.from_flat(lay, r) for r in spec["records"]]
    if "body" in spec:
        key, lay = BODY_OF_KIND[kind]
        assert key in d, f"{where}: no {key} decoded from a kind {kind} datagram"
        check_fields(lay, P.to_flat(lay, d[key]), spec["body"], f"{where} body")
        built[key] = P.from_flat(lay, spec["body"])
    if kind in (P.DGRAM_SUBSCRIBE, P.DGRAM_SUBSCRIBE_COOKIE):  # 1.0 lists no ids
        assert d["stream_ids"] == spec.get("stream_ids", []), where
        built["stream_ids"] = spec.get("stream_ids", [])
    if "entries" in spec:
        assert len(d["entries"]) == len(spec["entries"]) == spec["body"]["count"]
        for i, (e, want) in enumerate(zip(d["entries"], spec["entries"])):
            check_fields(P.STREAM_ENTRY, P.to_flat(P.STREAM_ENTRY, e), want, f"{where} entry {i}")
        built["entries"] = [P.from_flat(P.STREAM_ENTRY, e) for e in spec["entries"]]
    if kind == P.DGRAM_STREAMS_REQUEST:
        assert d["padding"] == spec["padding"], where
        built["padding"] = spec["padding"]
    return d, built


@pytest.mark.parametrize("path", BINS, ids=[b.stem for b in BINS])
def test_vector(path):
    spec, data = load(path)
    layout = spec["layout"]
    if layout == "record":
        lay = P.record_layout(spec["record_type"])
        d = P.decode_record(data)
        assert d["h"]["type"] == spec["record_type"]
        check_fields(lay, P.to_flat(lay, d), spec["fields"], path.name)
        assert P.encode_record(d) == data, "decode -> encode changed the bytes"
        assert P.encode(lay, P.from_flat(lay, spec["fields"])) == data, "json -> encode differs from the .bin"
        # The numpy dtype sees the same values as the struct codec.
        arr = __import__("numpy").frombuffer(data, lay.dtype)
        assert P.to_flat(lay, P.decode(lay, arr.tobytes())) == P.to_flat(lay, d)
        assert arr["h"]["seq"][0] == d["h"]["seq"]
    elif layout == "shm_header":
        lay = P.SHM_HEADER
        d = P.decode_shm_header(data)
        check_fields(lay, P.to_flat(lay, d), spec["fields"], path.name)
        assert P.encode_shm_header(d) == data
        assert P.encode(lay, P.from_flat(lay, spec["fields"])) == data
    elif layout == "datagram":
        d, built = check_datagram(spec, data, path.name)
        assert P.encode_datagram(d) == data, "decode -> encode changed the bytes"
        assert P.encode_datagram(built) == data, "json -> encode differs from the .bin"
    else:
        pytest.fail(f"{path.name}: unknown layout {layout!r}")


def test_nan_round_trips_as_the_daemon_writes_it():
    spec, data = load(VECTORS / "gaze_sample.bin")
    d = P.decode_record(data)
    assert math.isnan(d["eye"][1]["x_norm"]) and d["eye"][1]["valid"] == P.EYE_BLINK


def _mutate(data, offset, fmt, value):
    b = bytearray(data)
    import struct
    struct.pack_into(fmt, b, offset, value)
    return bytes(b)


@pytest.mark.parametrize("change,message", [
    (lambda d: d[:39], "need 40 bytes"),
    (lambda d: _mutate(d, 0, "<I", 0xDEADBEEF), "magic"),
    (lambda d: _mutate(d, 4, "<H", 2), "version 2"),
    (lambda d: _mutate(d, 6, "<H", 64), "unknown datagram kind 64"),
    (lambda d: _mutate(d, 8, "<I", 3), "records are 64"),     # head-pose stream, gaze-size records
    (lambda d: _mutate(d, 8, "<I", 99), "unknown stream 99"),
    (lambda d: _mutate(d, 14, "<H", 2), "does not hold 2"),
    (lambda d: _mutate(d, 14, "<H", 0), "does not hold 0"),
    (lambda d: d + b"\0", "does not hold"),
    (lambda d: d[:-1], "does not hold"),
])
def test_malformed_datagrams_are_refused_with_a_reason(change, message):
    _, data = load(VECTORS / "dgram_gaze.bin")
    with pytest.raises(ProtocolError, match=message):
        P.decode_datagram(change(data))


@pytest.mark.parametrize("name,message", [
    ("dgram_gaze_1_1", "does not hold 1 records"),
    ("dgram_subscribe_1_1", "SUBSCRIBE lists 3 stream ids"),
    ("dgram_challenge", "CHALLENGE body is 23"),
    ("dgram_subscribe_cookie", "SUBSCRIBE_COOKIE lists 3 stream ids"),
    ("dgram_time_request", "TIME body is 31"),
    ("dgram_time_reply", "TIME body is 31"),
    ("dgram_streams_reply", "says 3 entries of 48 bytes"),
])
def test_truncated_1_1_datagrams_are_refused(name, message):
    _, data = load(VECTORS / f"{name}.bin")
    with pytest.raises(ProtocolError, match=message):
        P.decode_datagram(data[:-1])


def test_a_streams_request_may_drop_its_padding():
    spec, data = load(VECTORS / "dgram_streams_request.bin")
    bare = P.streams_request_len(0)
    assert P.decode_datagram(data[:bare])["padding"] == 0
    assert P.decode_datagram(data)["padding"] == spec["padding"] == P.DGRAM_MAX - bare
    with pytest.raises(ProtocolError, match="STREAMS body is 23"):
        P.decode_datagram(data[:bare - 1])


def test_malformed_bodies_are_refused():
    _, sub = load(VECTORS / "dgram_subscribe.bin")
    _, ack = load(VECTORS / "dgram_ack.bin")
    with pytest.raises(ProtocolError, match="SUBSCRIBE body is 23"):
        P.decode_datagram(sub[:-1])
    with pytest.raises(ProtocolError, match="ACK/ERROR body is 17"):
        P.decode_datagram(ack + b"\0")
    with pytest.raises(ProtocolError, match="name: 32 bytes do not fit 32"):
        rec = P.decode_record(load(VECTORS / "device_status.bin")[1])
        rec["name"] = "x" * 32
        P.encode_record(rec)
    with pytest.raises(ProtocolError, match="missing field"):
        P.encode(P.HEAD_POSE, {"h": P.decode(P.RECORD_HEADER, bytes(32))})
    with pytest.raises(ProtocolError, match="says size 100"):
        P.decode_record(_mutate(load(VECTORS / "head_pose.bin")[1], 2, "<H", 100))

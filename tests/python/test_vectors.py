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
        d = P.decode_datagram(data)
        check_fields(P.DGRAM_HEADER, P.to_flat(P.DGRAM_HEADER, d["header"]), spec["header"], path.name + " header")
        built = {"header": P.from_flat(P.DGRAM_HEADER, spec["header"])}
        if "records" in spec:
            lay = P.record_layout(P.stream_record_type(spec["header"]["stream_id"]))
            assert len(d["records"]) == len(spec["records"]) == spec["header"]["count"]
            for i, (r, want) in enumerate(zip(d["records"], spec["records"])):
                check_fields(lay, P.to_flat(lay, r), want, f"{path.name} record {i}")
            built["records"] = [P.from_flat(lay, r) for r in spec["records"]]
        elif "body" in spec:
            key, lay = ("subscribe", P.SUBSCRIBE_BODY) if "subscribe" in d else ("ack", P.ACK_BODY)
            assert key in d, f"{path.name}: body of a kind {d['header']['kind']} datagram"
            check_fields(lay, P.to_flat(lay, d[key]), spec["body"], path.name + " body")
            built[key] = P.from_flat(lay, spec["body"])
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

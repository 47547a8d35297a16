"""fovea.udp_streams: the daemon's stream table over UDP (docs/protocol.md
§5.3), for a client with no segment to read (another host):

    streams = fovea.udp_streams("10.0.0.5", 4747)
    [s["name"] for s in streams]        # "gaze", ..., "gaze@hmd", ...
    streams.generation                  # ids hold for this daemon generation only

Each page is a full-size (1200-byte) request, zero-padded, because the daemon
answers with no more entries than fit in the request (a reply never amplifies).
Pages are asked from `first` = 0 on until `total` entries are in; a page of
another generation means the daemon restarted in between, and the listing
starts over."""

from __future__ import annotations

import secrets
import socket
import struct
from typing import Any, Dict, List, Optional, Tuple

from . import protocol as P
from .errors import ArgumentError, DaemonError, NoDaemonError, ProtocolError
from .segment import known_size
from .udp_exchange import TRIES, WAIT_S, exchange, send

_HDR = struct.Struct(P.DGRAM_HEADER.fmt)
_BODY = struct.Struct(P.STREAMS_BODY.fmt)
PAGE_TRIES = TRIES  # like the subscriber's handshake: three tries of 300 ms per page
PAGE_WAIT_S = WAIT_S
RESTARTS = 3  # listings started over when the generation changes between pages


class StreamList(list):
    """The listing: one dict per stream in id order, with the same keys as
    Client.streams() where UDP carries them (id, name, record_type,
    record_size, known_size, known, active); .generation is the daemon's."""

    generation: int = 0


def udp_streams(host: str = "127.0.0.1", port: int = P.UDP_DEFAULT_PORT, timeout: float = PAGE_WAIT_S) -> StreamList:
    """Every stream of the daemon at host:port (its UDP port). timeout: how
    long each of the three tries per page waits for its reply. NoDaemonError
    when nothing answers; DaemonError when the daemon refuses the request (a
    daemon before protocol 1.1's stream listing)."""
    port = port or P.UDP_DEFAULT_PORT
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not timeout > 0:
        raise ArgumentError(f"timeout must be a positive number of seconds, not {timeout!r}")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            sock.connect((host, port))
        except OSError as e:
            raise NoDaemonError(f"stream listing: udp {host}:{port}: {e.strerror or e}") from None
        return stream_listing(sock, f"{host}:{port}", timeout)


def stream_listing(sock: socket.socket, where: str, wait: float) -> StreamList:
    nonce = secrets.randbits(64)
    for _ in range(1 + RESTARTS):
        out, gen, total = StreamList(), None, None
        while total is None or len(out) < total:
            page_gen, body, entries = _page(sock, where, nonce, len(out), wait)
            if gen is not None and page_gen != gen:
                break  # the daemon restarted between pages: its ids may differ now
            gen, total = page_gen, body["total"]
            if not entries and len(out) < total:
                raise ProtocolError(f"stream listing from {where}: a page from stream {len(out)} holds no entry "
                                    f"of the {total} the daemon says it has")
            for i, e in enumerate(entries):
                if e["stream_id"] != len(out):
                    raise ProtocolError(f"stream listing from {where}: entry {i} of the page from stream "
                                        f"{body['first']} is stream {e['stream_id']}")
                out.append(_info(e))
        else:
            out.generation = gen
            return out
    raise NoDaemonError(f"stream listing from {where}: the daemon restarted during each of {1 + RESTARTS} listings")


def _info(e: Dict[str, Any]) -> Dict[str, Any]:
    return {"id": e["stream_id"], "name": e["name"], "record_type": e["record_type"],
            "record_size": e["record_size"], "known_size": known_size(e),
            "known": P.record_size(e["record_type"]) != 0, "active": bool(e["flags"] & P.STREAM_ACTIVE)}


def _page(sock: socket.socket, where: str, nonce: int, first: int,
          wait: float) -> Tuple[int, Dict[str, Any], List[Dict[str, Any]]]:
    """One page from stream `first`: (generation, reply body, entries)."""
    req = _HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, 1, P.DGRAM_STREAMS_REQUEST, 5, 0, 0, 0, 0, 0, 0)
    req += _BODY.pack(nonce, first, 0, 0, 0, 0, 0)
    req += bytes(P.DGRAM_MAX - len(req))  # room for the largest reply
    got = exchange(sock, lambda: send(sock, req), lambda data: _reply(data, where, nonce, first), wait, PAGE_TRIES)
    if got is None:
        raise NoDaemonError(f"no answer from a Fovea daemon at {where} to a stream listing "
                            f"({PAGE_TRIES} tries of {wait * 1000:g} ms)")
    return got


def _reply(data: bytes, where: str, nonce: int, first: int) -> Optional[Tuple[int, Dict[str, Any], List]]:
    """The page if data is the reply to this request; None for anything else
    (a late reply to an earlier page, stray datagrams)."""
    try:
        d = P.decode_datagram(data)
    except ProtocolError as e:
        if _ours(data, nonce):
            raise ProtocolError(f"stream listing from {where}: {e}") from None
        return None
    h = d["header"]
    if h["kind"] == P.DGRAM_ERROR and d["ack"]["client_nonce"] in (0, nonce):  # the daemon knows no nonce then
        raise DaemonError(f"the daemon at {where} refused the stream listing (status {d['ack']['status']}; "
                          f"a daemon before protocol 1.1's stream listing?)")
    if h["kind"] != P.DGRAM_STREAMS_REPLY:
        return None
    body = d["streams"]
    if body["client_nonce"] != nonce or body["first"] != min(first, body["total"]):
        return None
    return h["generation"], body, d["entries"]


def _ours(data: bytes, nonce: int) -> bool:
    """True for a STREAMS_REPLY to our nonce, however malformed after that."""
    if len(data) < _HDR.size + _BODY.size:
        return False
    h = _HDR.unpack_from(data)
    words = h[4]
    hsize = words * 8 if words else _HDR.size
    return (h[0] == P.DGRAM_MAGIC and h[3] == P.DGRAM_STREAMS_REPLY and len(data) >= hsize + _BODY.size
            and _BODY.unpack_from(data, hsize)[0] == nonce)

"""fovea.UdpSubscriber: subscribe to streams over UDP with a lease, renew it
at half time, validate data datagrams, count losses from dgram_seq gaps
(like libfovea's fovea_udp). Classic streams are subscribed in protocol 1.0
(any daemon answers); any other stream id in 1.1. Streams may be named: a
name that is not classic is looked up in the daemon's listing (udp_streams)
before subscribing, and again whenever the daemon's generation changes.
Datagrams of any minor are read: records of unknown types are skipped,
longer ones arrive as their known prefix."""

from __future__ import annotations

import secrets
import select
import socket
import struct
import time
from typing import Dict, Iterable, List, Optional, Tuple, Union

import numpy as np

from . import protocol as P
from .errors import ArgumentError, DaemonError, FoveaTimeout, NoDaemonError, ProtocolError
from .udp_exchange import AGAIN, WAIT_S, exchange, send
from .udp_streams import stream_listing

_HDR = struct.Struct(P.DGRAM_HEADER.fmt)
_SUB = struct.Struct(P.SUBSCRIBE_BODY.fmt)
_SUB_EXT = struct.Struct(P.SUBSCRIBE_EXT.fmt)
_EXT = struct.Struct(P.DGRAM_EXT.fmt)
_ACK = struct.Struct(P.ACK_BODY.fmt)
_CHALLENGE = struct.Struct(P.CHALLENGE_BODY.fmt)
_COOKIE = struct.Struct(P.COOKIE_BODY.fmt)
_HSZ = _HDR.size
# Per record type: (record size, opaque-bytes dtype, record dtype).
_TYPES = {rt: (lay.size, np.dtype((np.void, lay.size)), lay.dtype) for rt, lay in P.RECORD_LAYOUTS.items()}


def _stream_list(streams: Iterable[Union[int, str]]) -> List[Union[int, str]]:
    if isinstance(streams, (int, str)):
        streams = [streams]
    streams = list(streams)
    if not streams:
        raise ArgumentError("subscribe to at least one stream")
    for s in streams:
        if isinstance(s, str):
            if not s or len(s.encode("utf-8")) >= P.STREAM_NAME_MAX:
                raise ArgumentError(f"bad stream name {s!r}: 1 to {P.STREAM_NAME_MAX - 1} bytes")
        elif isinstance(s, bool) or not isinstance(s, int) or not 0 <= s <= 0xFFFFFFFF:
            raise ArgumentError(f"bad stream {s!r}: a name or an id")
    return streams


def needs_listing(streams: Iterable[Union[int, str]]) -> bool:
    """True when some stream is named by a name that is not classic: only the
    daemon's listing (udp_streams) knows its id."""
    return any(isinstance(s, str) and s not in P.STREAM_NAMES for s in _stream_list(streams))


def stream_ids(streams: Iterable[Union[int, str]], table: Optional[Dict[str, int]] = None,
               where: str = "") -> List[int]:
    """Sorted stream ids of names or ids. Classic names map locally; any
    other name by table (name -> id, of one daemon generation: udp_streams)."""
    ids = set()
    for s in _stream_list(streams):
        if isinstance(s, str):
            if s in P.STREAM_NAMES:
                s = P.STREAM_NAMES.index(s)
            elif table is not None and s in table:
                s = table[s]
            elif table is None:
                raise ArgumentError(f"stream {s!r} is not classic ({', '.join(P.STREAM_NAMES)}): its id needs "
                                    f"the daemon's listing")
            else:
                raise ArgumentError(f"the daemon at {where} has no stream named {s!r} "
                                    f"(it has: {', '.join(table)})")
        ids.add(s)
    if len(ids) > _MAX_IDS:
        raise ArgumentError(f"{len(ids)} streams: one subscription names at most {_MAX_IDS}")
    return sorted(ids)


def stream_mask(streams: Iterable[Union[int, str]]) -> int:
    """Bit mask of the stream ids below 32 (the SUBSCRIBE body's stream_mask)."""
    mask = 0
    for s in stream_ids(streams):
        if s < 32:
            mask |= 1 << s
    return mask


_MAX_IDS = (P.DGRAM_MAX - _HSZ - _SUB.size - _SUB_EXT.size) // 4


class UdpSubscriber:
    """streams: names or ids. Classic names map to their ids here; any other
    name ("gaze@hmd") is looked up in the daemon's listing on this host and
    port (udp_streams) before subscribing, and again when the daemon's
    generation changes: a restart may renumber the streams. .stream_names maps
    the current ids of the streams given by name to their names."""

    def __init__(self, host: str = "127.0.0.1", port: int = P.UDP_DEFAULT_PORT,
                 streams: Iterable[Union[int, str]] = ("gaze",), max_rate_hz: int = 0, batch: int = 1,
                 lease_ms: int = 5000):
        self.streams = _stream_list(streams)
        self.named = needs_listing(self.streams)  # ids come from the daemon's listing, per generation
        self.stream_names: Dict[int, str] = {}
        self.stream_ids: List[int] = []
        if not self.named:
            self._set_ids(stream_ids(self.streams))
        for name, v in (("max_rate_hz", max_rate_hz), ("batch", batch), ("lease_ms", lease_ms)):
            if not isinstance(v, int) or not 0 <= v <= 0xFFFFFFFF:
                raise ArgumentError(f"{name} must be an integer in [0, 2^32), not {v!r}")
        self.host, self.port = host, port or P.UDP_DEFAULT_PORT
        self.max_rate_hz, self.batch = max_rate_hz, batch
        self.requested_lease_ms = lease_ms or 5000
        self.lease_ms = self.requested_lease_ms
        self.nonce = secrets.randbits(64)
        self.cookie = None  # from the daemon's CHALLENGE (protocol §5.1): a daemon on another host wants it
        self.generation = 0
        self.lost = 0  # datagrams missed (gaps in dgram_seq), over all streams
        self._expect = {}  # stream id -> next dgram_seq
        self._retired = set()  # named: generations left behind (their late data is dropped unlooked-up)
        self._buf = bytearray(P.DGRAM_MAX + 64)
        self._next_renew = 0.0
        self._list_sock: Optional[socket.socket] = None  # its own, so listing replies and data never meet
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._poll = select.poll()
        self._poll.register(self.sock, select.POLLIN)
        try:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
            self.sock.connect((host, self.port))
            if self.named:
                self._resolve()
            self._handshake()
        except OSError as e:
            self._close_sockets()
            raise NoDaemonError(f"udp {host}:{self.port}: {e.strerror or e}") from None
        except BaseException:
            self._close_sockets()
            raise

    def _set_ids(self, ids: List[int]) -> None:
        self.stream_ids = ids
        self._id_set = frozenset(ids)
        self.mask = stream_mask(ids)
        self.minor = 0 if max(ids) < P.STREAM_COUNT else 1  # 1.0 whenever it suffices

    def _resolve(self) -> bool:
        """Maps the names to ids by the daemon's listing, of the listing's
        generation, which becomes ours. True if the ids changed."""
        where = f"{self.host}:{self.port}"
        if self._list_sock is None:
            self._list_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._list_sock.connect((self.host, self.port))
        table = stream_listing(self._list_sock, where, WAIT_S)
        by_name = {e["name"]: e["id"] for e in table}
        ids = stream_ids(self.streams, by_name, where)  # ArgumentError for a name the daemon lacks
        self.stream_names = {by_name[s]: s for s in self.streams if isinstance(s, str)}
        if self.generation and self.generation != table.generation:
            if len(self._retired) >= 16:
                self._retired.clear()
            self._retired.add(self.generation)
        self.generation = table.generation
        self._expect = {}
        changed = ids != self.stream_ids
        self._set_ids(ids)
        return changed

    def _new_generation(self, gen: int) -> bool:
        """The daemon's generation changed (it restarted, or reloaded another
        stream set): sequences start over, and named streams are resolved
        again, with a new subscription if their ids moved. True if data of
        generation gen may be delivered now."""
        if not self.named:
            self.generation = gen
            self._expect = {}
            return True
        if gen in self._retired:
            return False  # late data of a generation already left
        try:
            if self._resolve():
                self._send_subscribe()
        except ArgumentError:
            self._retired.add(gen)  # a stream gone in gen: said once, its data then dropped
            raise
        return self.generation == gen

    def _send_subscribe(self) -> None:
        words = 5 if self.minor else 0
        kind = P.DGRAM_SUBSCRIBE if self.cookie is None else P.DGRAM_SUBSCRIBE_COOKIE
        hdr = _HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, self.minor, kind, words, 0, 0, 0, 0, 0, 0)
        body = _SUB.pack(self.mask, self.max_rate_hz, self.batch, self.requested_lease_ms, self.nonce)
        if self.cookie is not None:  # the same body after the cookie
            body = _COOKIE.pack(self.cookie, 0) + body
        if self.minor:
            body += _SUB_EXT.pack(len(self.stream_ids), 0) + struct.pack(f"<{len(self.stream_ids)}I", *self.stream_ids)
        send(self.sock, hdr + body)
        # Renew at half the lease we asked for until an ACK tells the granted one.
        self._renew_at_half(self.lease_ms)

    def _renew_at_half(self, lease_ms: int) -> None:
        self._next_renew = time.monotonic() + lease_ms / 2000

    def _grant(self, lease_ms: int) -> None:
        """The lease an ACK of ours granted: renewals go out at half of it."""
        self.lease_ms = lease_ms
        self._renew_at_half(lease_ms)

    def _handshake(self) -> None:
        """Waits for the ACK (three tries of 300 ms): a missing daemon is an error now."""
        if exchange(self.sock, self._send_subscribe, self._take_ack) is None:
            raise NoDaemonError(f"no answer from a Fovea daemon at {self.host}:{self.port}")

    def _take_ack(self, data: bytes):
        """The handshake's answer in data: True for the ACK to our nonce, AGAIN
        when a challenge or a renumbering made us subscribe anew, None for
        anything else; DaemonError for a refusal."""
        if len(data) < _HSZ + _ACK.size:
            return None
        magic, _ver, _minor, kind, words, _sid, _rs, _cnt, gen, _ds, _fs = _HDR.unpack_from(data)
        hsize = words * 8 if words else _HSZ
        if magic != P.DGRAM_MAGIC or len(data) < hsize + _ACK.size:
            return None
        if kind == P.DGRAM_CHALLENGE:  # a daemon on another host: prove our address, then the ACK
            return AGAIN if self._take_challenge(data, hsize) else None
        nonce, lease, status = _ACK.unpack_from(data, hsize)
        if nonce != self.nonce:
            return None
        if kind == P.DGRAM_ERROR:
            if self.named and gen != self.generation and self._new_generation(gen):
                return AGAIN  # renumbered since the listing: asked again
            raise DaemonError(f"daemon at {self.host}:{self.port} refused the subscription (status {status})")
        if kind != P.DGRAM_ACK:
            return None
        self._grant(lease)
        if gen != self.generation:  # named: restarted since the listing
            self._new_generation(gen)
        return True

    def _take_challenge(self, data, hsize: int) -> bool:
        """Keeps a CHALLENGE's cookie and subscribes again with it at once."""
        if len(data) < hsize + _CHALLENGE.size:
            raise ProtocolError(f"challenge body of {len(data) - hsize} bytes (expected {_CHALLENGE.size})")
        nonce, cookie, _valid, _ = _CHALLENGE.unpack_from(data, hsize)
        if nonce != self.nonce:
            return False
        self.cookie = cookie
        self._send_subscribe()
        return True

    def fileno(self) -> int:
        return self.sock.fileno()

    def close(self) -> None:
        if self.sock.fileno() >= 0:
            try:
                if self.cookie is None:
                    words = 5 if self.minor else 0
                    self.sock.send(_HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, self.minor, P.DGRAM_UNSUBSCRIBE,
                                             words, 0, 0, 0, 0, 0, 0))
                else:  # a daemon on another host drops only an unsubscribe that proves the address
                    self.sock.send(_HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, 1, P.DGRAM_UNSUBSCRIBE, 5,
                                             0, 0, 0, 0, 0, 0) + _COOKIE.pack(self.cookie, 0))
            except OSError:
                pass
        self._close_sockets()

    def _close_sockets(self) -> None:
        self.sock.close()
        if self._list_sock is not None:
            self._list_sock.close()
            self._list_sock = None

    def __enter__(self) -> "UdpSubscriber":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def recv(self, timeout: Optional[float] = None) -> Tuple[int, np.ndarray]:
        """The records of the next data datagram: (stream_id, numpy batch).
        Renews the lease when due; raises FoveaTimeout after timeout seconds and
        ProtocolError for a datagram that does not follow the protocol. Past
        the deadline (at once for timeout=0) what is already queued is still
        read, up to 64 datagrams: timeout=0 takes it without blocking."""
        deadline = None if timeout is None else time.monotonic() + timeout
        buf = self._buf
        after_deadline = 0
        while True:
            now = time.monotonic()
            if now >= self._next_renew:
                self._send_subscribe()
            late = deadline is not None and now >= deadline
            if late:
                after_deadline += 1
                if after_deadline > 64:
                    raise FoveaTimeout(f"no datagram within {timeout:g} s")
            # What is queued is read at once; poll only when nothing is (one
            # system call per datagram at high rates, not two).
            try:
                n = self.sock.recv_into(buf, 0, socket.MSG_DONTWAIT)
            except BlockingIOError:
                if late:
                    raise FoveaTimeout(f"no datagram within {timeout:g} s") from None
                wait = (self._next_renew if deadline is None else min(deadline, self._next_renew)) - now
                self._poll.poll(max(0, int(wait * 1000 + 0.999)))
                continue  # the renewal and the deadline are judged again
            except ConnectionRefusedError:
                continue  # ICMP port unreachable while the daemon restarts
            sid, records = self._parse(n)
            if records is not None:
                return sid, records

    def _parse(self, n: int):
        buf = self._buf
        if n < _HSZ:
            raise ProtocolError(f"datagram of {n} bytes is shorter than a header")
        if n > P.DGRAM_MAX:
            raise ProtocolError(f"datagram of {n} bytes exceeds {P.DGRAM_MAX}")
        magic, version, minor, kind, words, sid, rsize, count, gen, dseq, _first = _HDR.unpack_from(buf)
        if magic != P.DGRAM_MAGIC:
            raise ProtocolError(f"bad datagram magic {magic:#x}")
        if version != P.PROTOCOL_VERSION:
            raise ProtocolError(f"datagram protocol {version}, expected {P.PROTOCOL_VERSION}")
        if minor == 0 and words:
            raise ProtocolError(f"1.0 datagram with header_words {words}")
        hsize = words * 8 if words else _HSZ
        if hsize < _HSZ or hsize > n:
            raise ProtocolError(f"datagram header of {hsize} bytes in a {n}-byte datagram")
        body = n - hsize
        if kind in (P.DGRAM_ACK, P.DGRAM_ERROR):
            if body != _ACK.size if minor == 0 else body < _ACK.size:
                raise ProtocolError(f"ack body of {body} bytes (expected {_ACK.size})")
            nonce, lease, status = _ACK.unpack_from(buf, hsize)
            if nonce != self.nonce:
                return sid, None
            if kind == P.DGRAM_ACK:
                self._grant(lease)
            # A restarted daemon answers the renewal: its ids may differ (an
            # id it lacks gets an ERROR), so named streams are resolved again.
            if self.named and gen != self.generation:
                self._new_generation(gen)
            return sid, None
        if kind == P.DGRAM_CHALLENGE:  # the cookie's epochs ran out: renew with the new one
            self._take_challenge(memoryview(buf)[:n], hsize)
            return sid, None
        if kind != P.DGRAM_DATA:
            if minor > P.PROTOCOL_MINOR and kind > P.DGRAM_SUBSCRIBE_COOKIE:
                return sid, None  # a kind of a later minor: skipped
            raise ProtocolError(f"unexpected datagram kind {kind} from the daemon")
        if minor == 0:
            rtype = P.STREAM_RECORD_TYPE.get(sid, 0)
            if not rtype:
                raise ProtocolError(f"1.0 data for stream {sid}, which 1.0 does not have")
        else:
            if hsize < P.DGRAM_HEADER_1_1:
                raise ProtocolError(f"1.{minor} data datagram with a {hsize}-byte header")
            rtype = _EXT.unpack_from(buf, _HSZ)[0]
        want, void, dtype = _TYPES.get(rtype, (P.RECORD_HEADER.size, None, None))
        if rsize < want or (minor == 0 and rsize != want):  # 1.0: exact; later minors: may be longer
            raise ProtocolError(f"data for stream {sid} with record size {rsize} (type {rtype} needs {want})")
        if count == 0 or count * rsize != body:
            raise ProtocolError(f"{body} body bytes do not hold {count} records of {rsize}")
        if dtype is None:
            return sid, None  # a record type this client does not know: skipped
        if gen != self.generation and not self._new_generation(gen):  # daemon restarted
            return sid, None  # of a generation whose ids we have not resolved
        if self.named and sid not in self._id_set:
            return sid, None  # sent for the ids we asked for before a restart renumbered them
        exp = self._expect.get(sid)
        if exp is not None and dseq > exp:
            self.lost += dseq - exp
        self._expect[sid] = dseq + 1
        # The known prefix of each record, copied as opaque bytes (one memcpy
        # each), then viewed as records.
        raw = np.ndarray((count,), void, buffer=buf, offset=hsize, strides=(rsize,)).copy()
        return sid, raw.view(dtype)

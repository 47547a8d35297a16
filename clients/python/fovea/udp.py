"""fovea.UdpSubscriber: subscribe to streams over UDP with a lease, renew it
at half time, validate data datagrams, count losses from dgram_seq gaps
(like libfovea's fovea_udp)."""

from __future__ import annotations

import secrets
import select
import socket
import struct
import time
from typing import Iterable, Optional, Tuple, Union

import numpy as np

from . import protocol as P
from .errors import ArgumentError, DaemonError, FoveaTimeout, NoDaemonError, ProtocolError

_HDR = struct.Struct(P.DGRAM_HEADER.fmt)
_SUB = struct.Struct(P.SUBSCRIBE_BODY.fmt)
_ACK = struct.Struct(P.ACK_BODY.fmt)
_HSZ = _HDR.size
# Per stream id: (record size, opaque-bytes dtype, record dtype).
_STREAM_TYPES = {sid: (P.record_size(rt), np.dtype((np.void, P.record_size(rt))), P.record_dtype(rt))
                 for sid, rt in P.STREAM_RECORD_TYPE.items()}
ACK_TRIES = 3
ACK_WAIT_S = 0.3


def stream_mask(streams: Iterable[Union[int, str]]) -> int:
    """Bit mask of stream ids or protocol v1 names."""
    if isinstance(streams, (int, str)):
        streams = [streams]
    mask = 0
    for s in streams:
        if isinstance(s, str):
            if s not in P.STREAM_NAMES:
                raise ArgumentError(f"unknown stream {s!r} (known: {', '.join(P.STREAM_NAMES)})")
            s = P.STREAM_NAMES.index(s)
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < P.STREAM_COUNT:
            raise ArgumentError(f"bad stream {s!r}: ids are 0..{P.STREAM_COUNT - 1}")
        mask |= 1 << s
    if not mask:
        raise ArgumentError("subscribe to at least one stream")
    return mask


class UdpSubscriber:
    def __init__(self, host: str = "127.0.0.1", port: int = P.UDP_DEFAULT_PORT,
                 streams: Iterable[Union[int, str]] = ("gaze",), max_rate_hz: int = 0, batch: int = 1,
                 lease_ms: int = 5000):
        self.mask = stream_mask(streams)
        for name, v in (("max_rate_hz", max_rate_hz), ("batch", batch), ("lease_ms", lease_ms)):
            if not isinstance(v, int) or not 0 <= v <= 0xFFFFFFFF:
                raise ArgumentError(f"{name} must be an integer in [0, 2^32), not {v!r}")
        self.host, self.port = host, port or P.UDP_DEFAULT_PORT
        self.max_rate_hz, self.batch = max_rate_hz, batch
        self.requested_lease_ms = lease_ms or 5000
        self.lease_ms = self.requested_lease_ms
        self.nonce = secrets.randbits(64)
        self.generation = 0
        self.lost = 0  # datagrams missed (gaps in dgram_seq), over all streams
        self._expect = [None] * P.STREAM_COUNT
        self._buf = bytearray(P.DGRAM_MAX + 64)
        self._next_renew = 0.0
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._poll = select.poll()
        self._poll.register(self.sock, select.POLLIN)
        try:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
            self.sock.connect((host, self.port))
            self._handshake()
        except OSError as e:
            self.sock.close()
            raise NoDaemonError(f"udp {host}:{self.port}: {e.strerror or e}") from None
        except BaseException:
            self.sock.close()
            raise

    def _send_subscribe(self) -> None:
        hdr = _HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, P.DGRAM_SUBSCRIBE, 0, 0, 0, 0, 0, 0)
        body = _SUB.pack(self.mask, self.max_rate_hz, self.batch, self.requested_lease_ms, self.nonce)
        self.sock.send(hdr + body)
        # Renew at half the lease we asked for until an ACK tells the granted one.
        self._next_renew = time.monotonic() + self.lease_ms / 2000

    def _handshake(self) -> None:
        """Waits for the ACK (three tries of 300 ms): a missing daemon is an error now."""
        for _ in range(ACK_TRIES):
            self._send_subscribe()
            until = time.monotonic() + ACK_WAIT_S
            while (left := until - time.monotonic()) > 0:
                if not select.select([self.sock], [], [], left)[0]:
                    continue
                try:
                    n = self.sock.recv_into(self._buf)
                except ConnectionRefusedError:
                    continue  # ICMP port unreachable: nobody there (yet)
                if n != _HSZ + _ACK.size:
                    continue
                magic, _ver, kind, _sid, _rs, _cnt, gen, _ds, _fs = _HDR.unpack_from(self._buf)
                nonce, lease, status = _ACK.unpack_from(self._buf, _HSZ)
                if magic != P.DGRAM_MAGIC or nonce != self.nonce:
                    continue
                if kind == P.DGRAM_ERROR:
                    raise DaemonError(f"daemon at {self.host}:{self.port} refused the subscription "
                                      f"(status {status})")
                if kind == P.DGRAM_ACK:
                    self.lease_ms = lease
                    self.generation = gen
                    self._next_renew = time.monotonic() + lease / 2000
                    return
        raise NoDaemonError(f"no answer from a Fovea daemon at {self.host}:{self.port}")

    def fileno(self) -> int:
        return self.sock.fileno()

    def close(self) -> None:
        if self.sock.fileno() >= 0:
            try:
                self.sock.send(_HDR.pack(P.DGRAM_MAGIC, P.PROTOCOL_VERSION, P.DGRAM_UNSUBSCRIBE, 0, 0, 0, 0, 0, 0))
            except OSError:
                pass
            self.sock.close()

    def __enter__(self) -> "UdpSubscriber":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def recv(self, timeout: Optional[float] = None) -> Tuple[int, np.ndarray]:
        """The records of the next data datagram: (stream_id, numpy batch).
        Renews the lease when due; raises FoveaTimeout after timeout seconds and
        ProtocolError for a datagram that does not follow the protocol."""
        deadline = None if timeout is None else time.monotonic() + timeout
        buf = self._buf
        while True:
            now = time.monotonic()
            if now >= self._next_renew:
                self._send_subscribe()
            if deadline is not None and now >= deadline:
                raise FoveaTimeout(f"no datagram within {timeout:g} s")
            wait = self._next_renew - now if deadline is None else min(deadline, self._next_renew) - now
            if not self._poll.poll(max(0, int(wait * 1000 + 0.999))):
                continue
            try:
                n = self.sock.recv_into(buf)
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
        magic, version, kind, sid, rsize, count, gen, dseq, _first = _HDR.unpack_from(buf)
        if magic != P.DGRAM_MAGIC:
            raise ProtocolError(f"bad datagram magic {magic:#x}")
        if version != P.PROTOCOL_VERSION:
            raise ProtocolError(f"datagram protocol {version}, expected {P.PROTOCOL_VERSION}")
        body = n - _HSZ
        if kind in (P.DGRAM_ACK, P.DGRAM_ERROR):
            if body != _ACK.size:
                raise ProtocolError(f"ack body of {body} bytes (expected {_ACK.size})")
            nonce, lease, status = _ACK.unpack_from(buf, _HSZ)
            if kind == P.DGRAM_ACK and nonce == self.nonce:
                self.lease_ms = lease
                self._next_renew = time.monotonic() + lease / 2000
            return sid, None
        if kind != P.DGRAM_DATA:
            raise ProtocolError(f"unexpected datagram kind {kind} from the daemon")
        want, void, dtype = _STREAM_TYPES.get(sid, (0, None, None))
        if not want or rsize != want:
            raise ProtocolError(f"data for stream {sid} with record size {rsize} (expected {want})")
        if count == 0 or count * rsize != body:
            raise ProtocolError(f"{body} body bytes do not hold {count} records of {rsize}")
        if gen != self.generation:  # daemon restarted: sequences start over
            self.generation = gen
            self._expect = [None] * P.STREAM_COUNT
        exp = self._expect[sid]
        if exp is not None and dseq > exp:
            self.lost += dseq - exp
        self._expect[sid] = dseq + 1
        # Copied as opaque bytes (a memcpy), then viewed as records.
        raw = np.frombuffer(buf, void, count, _HSZ).copy()
        return sid, raw.view(dtype)

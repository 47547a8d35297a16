"""A read-only mapping of the daemon's shared-memory segment, validated like
libfovea's fovea_check_header, with single-load reads of its atomic words.

Atomic words are read through memoryview casts in native order: each index is
one aligned 8- or 4-byte load (struct's "<Q" assembles bytes one by one and
could tear). The protocol is little-endian, so this client needs a
little-endian host; it also relies on x86-64's load ordering (TSO) for the
seqlock, since pure Python cannot issue an acquire fence.
"""

from __future__ import annotations

import mmap
import os
import sys

import numpy as np

from . import protocol as P
from .errors import NoDaemonError, ProtocolError
from .names import SHM_DIR

if sys.byteorder != "little":  # pragma: no cover
    raise ImportError("fovea reads the little-endian protocol with native loads: big-endian hosts are unsupported")

HEADER_SIZE = P.SHM_HEADER.size
_DESC0 = P.SHM_HEADER.offset("streams")
_DESC_SIZE = P.STREAM_DESC.size
_OFF_STATE = P.SHM_HEADER.offset("state")
_OFF_NOTIFY_ANY = P.SHM_HEADER.offset("notify_any")
_OFF_HEARTBEAT = P.SHM_HEADER.offset("heartbeat_ns")
_OFF_WRITE_SEQ = P.STREAM_DESC.offset("write_seq")
_OFF_NOTIFY = P.STREAM_DESC.offset("notify")


def check_header(h: dict, size: int) -> None:
    """Raises ProtocolError unless header dict h describes a sane segment of size bytes."""
    if h["magic"] != P.SHM_MAGIC:
        raise ProtocolError("shared memory has no Fovea magic (daemon still starting?)")
    if h["version"] != P.PROTOCOL_VERSION:
        raise ProtocolError(f"daemon speaks protocol {h['version']}, this client {P.PROTOCOL_VERSION}")
    if h["header_size"] != HEADER_SIZE or h["segment_size"] != size or h["stream_count"] > P.MAX_STREAMS:
        raise ProtocolError(f"shared memory header is inconsistent (header {h['header_size']} bytes, "
                            f"segment {h['segment_size']} vs mapping {size}, {h['stream_count']} streams)")
    for i in range(h["stream_count"]):
        d = h["streams"][i]
        n = d["slot_count"]
        want = P.record_size(d["record_type"])
        # An unknown type passes only with record_size 0, as in libfovea;
        # Reader refuses such a stream instead of dividing by its size.
        if (d["record_size"] != want or n == 0 or n & (n - 1)
                or d["slot_size"] < d["record_size"] + P.SLOT_HEADER_SIZE or d["slot_size"] % 8
                or d["ring_offset"] % 8 or d["ring_offset"] > size
                or d["slot_size"] * n > size - d["ring_offset"]):
            raise ProtocolError(f"stream {i} descriptor is inconsistent (type {d['record_type']}, record "
                                f"{d['record_size']}, slot {d['slot_size']} x {n} at {d['ring_offset']})")


class Segment:
    """One attachment: the mapping, its inode (identity) and its header."""

    def __init__(self, name: str):
        path = SHM_DIR + name
        try:
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
        except FileNotFoundError:
            raise NoDaemonError(f"no daemon: shared memory {path} does not exist") from None
        except OSError as e:
            raise NoDaemonError(f"shared memory {path}: {e.strerror}") from None
        try:
            st = os.fstat(fd)
            if st.st_size < HEADER_SIZE:
                raise ProtocolError(f"shm {name} is {st.st_size} bytes, too small to be a Fovea segment")
            self.mm = mmap.mmap(fd, st.st_size, flags=mmap.MAP_SHARED, prot=mmap.PROT_READ)
        finally:
            os.close(fd)
        self.name = name
        self.size = st.st_size
        self.ino = st.st_ino
        whole = memoryview(self.mm)
        self.u64 = whole[: self.size - self.size % 8].cast("Q")
        self.u32 = whole[: self.size - self.size % 4].cast("I")
        if self.u64[0] != P.SHM_MAGIC:  # magic is written last: check before trusting the rest
            raise ProtocolError("shared memory has no Fovea magic (daemon still starting?)")
        self.header = P.decode_shm_header(self.mm[:HEADER_SIZE])
        check_header(self.header, self.size)
        self.generation = self.header["generation"]
        self.stream_count = self.header["stream_count"]
        self.base_address = np.frombuffer(self.mm, np.uint8).ctypes.data

    # Atomic words, re-read on every call.
    def state(self) -> int:
        return self.u32[_OFF_STATE // 4]

    def heartbeat_ns(self) -> int:
        return self.u64[_OFF_HEARTBEAT // 8]  # unsigned view of an int64 that is always positive

    def notify_any(self) -> int:
        return self.u32[_OFF_NOTIFY_ANY // 4]

    def desc(self, stream: int) -> dict:
        return self.header["streams"][stream]

    def write_seq_index(self, stream: int) -> int:
        return (_DESC0 + stream * _DESC_SIZE + _OFF_WRITE_SEQ) // 8

    def notify_index(self, stream: int) -> int:
        return (_DESC0 + stream * _DESC_SIZE + _OFF_NOTIFY) // 4

    def live_header(self) -> dict:
        """A fresh decode of the header (heartbeat, write_seq, demand, flags...)."""
        return P.decode_shm_header(self.mm[:HEADER_SIZE])

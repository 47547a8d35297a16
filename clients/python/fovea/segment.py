"""A read-only mapping of the daemon's shared-memory segment, validated like
libfovea's fovea_check_header, with single-load reads of its atomic words.

Atomic words are read through memoryview casts in native order: each index is
one aligned 8- or 4-byte load (struct's "<Q" assembles bytes one by one and
could tear). The protocol is little-endian, so this client needs a
little-endian host. Pure Python cannot issue the seqlock's acquire fences:
on CPUs other than x86 the readers take them from libfovea (fovea.native).
The segment is untrusted: it must belong to the runtime folder's owner, its
header is decoded once into a dict and validated as that copy, and the
mapping is guarded against SIGBUS when libfovea is there.
"""

from __future__ import annotations

import mmap
import os
import sys
import weakref
from typing import Optional

import numpy as np

from . import native
from . import protocol as P
from .errors import NoDaemonError, ProtocolError
from .names import SHM_DIR, check_owner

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


def _desc_ok(d: dict, i: int, size: int) -> bool:
    """Its ring inside the mapping, its record at least a record header; any type."""
    n = d["slot_count"]
    return (d["stream_id"] == i and d["record_size"] >= P.RECORD_HEADER.size and n != 0 and not n & (n - 1)
            and d["slot_size"] >= d["record_size"] + P.SLOT_HEADER_SIZE and d["slot_size"] % 8 == 0
            and d["ring_offset"] % 8 == 0 and d["ring_offset"] <= size
            and d["slot_size"] * n <= size - d["ring_offset"])


def stream_total(h: dict) -> int:
    """Every stream of a segment (a 1.0 segment has only its inline ones)."""
    return h["stream_total"] or h["stream_count"]


def check_header(h: dict, size: int, table=None) -> None:
    """Raises ProtocolError unless header dict h describes a sane segment of
    size bytes, by libfovea's rules (docs/protocol.md section 8): any minor,
    a header at least as long as this client knows, streams of any type.
    table: the decoded stream-table descriptors (ids >= stream_count)."""
    check_basics(h, size)
    total = stream_total(h)
    descs = list(h["streams"][: h["stream_count"]]) + list(table or [])
    if len(descs) != total:
        raise ProtocolError(f"{len(descs)} stream descriptors decoded for {total} streams")
    for i, d in enumerate(descs):
        if not _desc_ok(d, i, size):
            raise ProtocolError(f"stream {i} descriptor is inconsistent (type {d['record_type']}, record "
                                f"{d['record_size']}, slot {d['slot_size']} x {d['slot_count']} at {d['ring_offset']})")


def check_basics(h: dict, size: int) -> None:
    """Magic, major version, header and segment sizes, stream counts."""
    if h["magic"] != P.SHM_MAGIC:
        raise ProtocolError("shared memory has no Fovea magic (daemon still starting?)")
    if h["version"] != P.PROTOCOL_VERSION:
        raise ProtocolError(f"daemon speaks protocol {h['version']}, this client {P.PROTOCOL_VERSION}")
    if (h["header_size"] < HEADER_SIZE or h["header_size"] % 8 or h["header_size"] > size
            or h["segment_size"] != size or h["stream_count"] > P.MAX_STREAMS):
        raise ProtocolError(f"shared memory header is inconsistent (header {h['header_size']} bytes, "
                            f"segment {h['segment_size']} vs mapping {size}, {h['stream_count']} streams)")
    if stream_total(h) < h["stream_count"]:
        raise ProtocolError(f"stream_total {stream_total(h)} < stream_count {h['stream_count']}")
    table_fits(h, size)


def table_fits(h: dict, size: int) -> None:
    """Raises ProtocolError unless the stream table lies inside the mapping."""
    n = stream_total(h) - h["stream_count"]
    if n <= 0:
        return
    step, off = h["stream_desc_size"], h["stream_table_offset"]
    if step < _DESC_SIZE or step % 8 or off < h["header_size"] or off % 8 or off > size or n > (size - off) // step:
        raise ProtocolError(f"stream table of {n} entries of {step} bytes at {off} does not fit {size} bytes")


def known_size(d: dict) -> int:
    """Bytes a reader copies of d's records: all of an unknown type's, the
    known prefix of a longer known one; 0 if a known type's is too short."""
    known = P.record_size(d["record_type"])
    if not known:
        return d["record_size"]
    return known if d["record_size"] >= known else 0


class Segment:
    """One attachment: the mapping, its inode (identity) and its header."""

    def __init__(self, name: str, owner: Optional[int] = None, runtime_dir: str = ""):
        """owner: the uid the segment must belong to (None: not checked, for tools)."""
        path = SHM_DIR + name
        try:
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
        except FileNotFoundError:
            raise NoDaemonError(f"no daemon: shared memory {path} does not exist") from None
        except OSError as e:
            raise NoDaemonError(f"shared memory {path}: {e.strerror}") from None
        try:
            st = os.fstat(fd)
            if owner is not None:
                check_owner(st, owner, "shm " + name, runtime_dir)
            if st.st_size < HEADER_SIZE:
                raise ProtocolError(f"shm {name} is {st.st_size} bytes, too small to be a Fovea segment")
            self.mm = mmap.mmap(fd, st.st_size, flags=mmap.MAP_SHARED, prot=mmap.PROT_READ)
        finally:
            os.close(fd)
        self.name = name
        self.size = st.st_size
        self.ino = st.st_ino
        self.base_address = np.frombuffer(self.mm, np.uint8).ctypes.data
        # From here a truncation reads zeros instead of SIGBUS (libfovea's guard).
        self.guard = native.guard(self.base_address, self.size)
        weakref.finalize(self, native.unguard, self.guard)
        whole = memoryview(self.mm)
        self.u64 = whole[: self.size - self.size % 8].cast("Q")
        self.u32 = whole[: self.size - self.size % 4].cast("I")
        if self.u64[0] != P.SHM_MAGIC:  # magic is written last: check before trusting the rest
            raise ProtocolError("shared memory has no Fovea magic (daemon still starting?)")
        self.header = P.decode_shm_header(self.mm[:HEADER_SIZE])
        h = self.header
        check_basics(h, self.size)  # before the counts below are trusted
        self._desc_offsets = [_DESC0 + i * _DESC_SIZE for i in range(h["stream_count"])]
        self._desc_offsets += [h["stream_table_offset"] + i * h["stream_desc_size"]
                               for i in range(max(0, stream_total(h) - h["stream_count"]))]
        self._table = [P.decode_stream_desc(self.mm, off) for off in self._desc_offsets[h["stream_count"]:]]
        check_header(h, self.size, self._table)
        self.generation = h["generation"]
        self.minor = h["minor_version"]
        self.stream_count = stream_total(h)  # every stream, classic and not
        if native.tripped(self.guard):
            raise ProtocolError(f"shm {name} was truncated while being read")

    def truncated(self) -> bool:
        """True once the segment's file was cut under this mapping (it reads zeros now)."""
        return native.tripped(self.guard)

    # Atomic words, re-read on every call.
    def state(self) -> int:
        return self.u32[_OFF_STATE // 4]

    def heartbeat_ns(self) -> int:
        return self.u64[_OFF_HEARTBEAT // 8]  # unsigned view of an int64 that is always positive

    def notify_any(self) -> int:
        return self.u32[_OFF_NOTIFY_ANY // 4]

    def desc(self, stream: int) -> dict:
        """Descriptor of stream id, as validated at attach (write_seq etc. not live)."""
        h = self.header
        return h["streams"][stream] if stream < h["stream_count"] else self._table[stream - h["stream_count"]]

    def live_desc(self, stream: int) -> dict:
        """A fresh decode of stream id's descriptor (write_seq, demand, flags...)."""
        return P.decode_stream_desc(self.mm, self._desc_offsets[stream])

    def find(self, name: str) -> Optional[int]:
        for i in range(self.stream_count):
            if self.desc(i)["name"] == name:
                return i
        return None

    def write_seq_index(self, stream: int) -> int:
        return (self._desc_offsets[stream] + _OFF_WRITE_SEQ) // 8

    def notify_index(self, stream: int) -> int:
        return (self._desc_offsets[stream] + _OFF_NOTIFY) // 4

    def live_header(self) -> dict:
        """A fresh decode of the header (heartbeat, write_seq, demand, flags...)."""
        return P.decode_shm_header(self.mm[:HEADER_SIZE])

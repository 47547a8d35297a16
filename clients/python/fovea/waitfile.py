"""The daemon's wait file (docs/protocol.md §4.5, counted waits), mapped
writable: a reader announces there that it sleeps on a stream's notify word,
so the daemon makes the wake syscall only for words someone sleeps on.
Without it (a 1.0 daemon, no write permission) the reader just does not
announce, and the daemon still wakes it, later."""

from __future__ import annotations

import mmap
import os
from typing import Optional

import numpy as np

from . import protocol as P

_SIZE = P.WAIT_COUNTS.size
_OFF_WAITERS = P.WAIT_COUNTS.offset("waiters")


class WaitFile:
    def __init__(self, mm: mmap.mmap):
        self._mm = mm
        self._u32 = memoryview(mm).cast("I")
        self._base = np.frombuffer(mm, np.uint8).ctypes.data

    @staticmethod
    def open(runtime_dir: str, segment, owner: Optional[int] = None) -> Optional["WaitFile"]:
        if not segment.header.get("wait_flags", 0) & P.SHM_WAIT_COUNTED:
            return None
        try:
            fd = os.open(os.path.join(runtime_dir, P.WAIT_FILE), os.O_RDWR | os.O_NOFOLLOW | os.O_CLOEXEC)
        except OSError:
            return None
        try:
            st = os.fstat(fd)
            if st.st_size < _SIZE or (owner is not None and st.st_uid != owner):
                return None  # not the daemon's: do not announce there
            mm = mmap.mmap(fd, _SIZE, flags=mmap.MAP_SHARED, prot=mmap.PROT_READ | mmap.PROT_WRITE)
        finally:
            os.close(fd)
        w = P.decode(P.WAIT_COUNTS, mm[:_SIZE])
        if w["magic"] != P.WAIT_MAGIC or w["generation"] != segment.generation:
            return None
        return WaitFile(mm)

    def address(self, stream: int) -> Optional[int]:
        """Address of stream's waiter count, for futex_add; None past the slots."""
        return self._base + _OFF_WAITERS + 4 * stream if stream < P.WAIT_SLOTS else None

    def count(self, stream: int) -> int:
        return self._u32[(_OFF_WAITERS >> 2) + stream]

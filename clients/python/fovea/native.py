"""What pure Python cannot do itself, borrowed from libfovea through ctypes
when it is there: the seqlock's acquire fences on weakly ordered CPUs
(aarch64: loads may be reordered, x86-64 keeps them in order) and the SIGBUS
guard that turns a segment truncated under the reader into zero pages.

libfovea is looked up at $FOVEA_LIBRARY, then $FOVEA_BUILD_DIR/lib, then the
system's library path. Without it, the client still works on x86-64 (its
loads are ordered; a truncated segment then kills the process with SIGBUS, as
it would any mmap reader) and refuses to read rings elsewhere.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import platform
from typing import Optional

# CPUs whose loads are not reordered with other loads (TSO).
_ORDERED = {"x86_64", "amd64", "i386", "i686", "x86"}
NEEDS_FENCE = platform.machine().lower() not in _ORDERED


def _candidates():
    env = os.environ.get("FOVEA_LIBRARY")
    if env:
        yield env
    build = os.environ.get("FOVEA_BUILD_DIR")
    if build:
        for sub in ("lib", "clients/c"):
            for name in ("libfovea.so", "libfovea.so.1"):
                yield os.path.join(build, sub, name)
    found = ctypes.util.find_library("fovea")
    if found:
        yield found


def _load() -> Optional[ctypes.CDLL]:
    for path in _candidates():
        try:
            lib = ctypes.CDLL(path)
            lib.fovea_acquire_fence  # an older libfovea lacks these: keep looking
            lib.fovea_shm_guard
        except (OSError, AttributeError):
            continue
        lib.fovea_acquire_fence.restype = None
        lib.fovea_acquire_fence.argtypes = []
        lib.fovea_shm_guard.restype = ctypes.c_int
        lib.fovea_shm_guard.argtypes = [ctypes.c_void_p, ctypes.c_size_t]
        lib.fovea_shm_unguard.restype = None
        lib.fovea_shm_unguard.argtypes = [ctypes.c_int]
        lib.fovea_shm_guard_tripped.restype = ctypes.c_int
        lib.fovea_shm_guard_tripped.argtypes = [ctypes.c_int]
        return lib
    return None


_lib = _load()


def available() -> bool:
    return _lib is not None


def fence() -> None:
    """An acquire fence: loads before it complete before loads after it."""
    _lib.fovea_acquire_fence()


def guard(address: int, size: int) -> int:
    """Guards a mapping against SIGBUS on truncation; the slot, or -1 (no libfovea / full)."""
    return _lib.fovea_shm_guard(address, size) if _lib else -1


def unguard(slot: int) -> None:
    if _lib and slot >= 0:
        _lib.fovea_shm_unguard(slot)


def tripped(slot: int) -> bool:
    return bool(_lib and slot >= 0 and _lib.fovea_shm_guard_tripped(slot))

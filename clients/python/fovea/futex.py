"""FUTEX_WAIT on a word of a shared mapping, through ctypes (no extension).

The daemon increments a stream's ``notify`` word and FUTEX_WAKEs it on every
publish; a reader sleeps in the kernel until then. ctypes releases the GIL for
the call, so other Python threads run while one waits.
"""

from __future__ import annotations

import ctypes
import errno
import os
import platform

_SYS_FUTEX = {"x86_64": 202, "aarch64": 98, "arm64": 98, "riscv64": 98, "ppc64le": 221, "s390x": 238}
FUTEX_WAIT = 0  # not FUTEX_PRIVATE_FLAG: the word is shared between processes
FUTEX_WAKE = 1


class _Timespec(ctypes.Structure):
    _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]


_libc = ctypes.CDLL(None, use_errno=True)
_syscall = _libc.syscall
_syscall.restype = ctypes.c_long
_nr = _SYS_FUTEX.get(platform.machine())


def futex_wait(addr: int, expected: int, timeout_s: float) -> bool:
    """Sleeps while the u32 at addr equals expected, at most timeout_s.
    Returns False on timeout, True when woken or when the word had changed."""
    if _nr is None:
        raise OSError(errno.ENOSYS, f"futex syscall number unknown for {platform.machine()}")
    ns = max(0, int(timeout_s * 1e9))
    ts = _Timespec(ns // 1_000_000_000, ns % 1_000_000_000)
    r = _syscall(ctypes.c_long(_nr), ctypes.c_void_p(addr), ctypes.c_long(FUTEX_WAIT),
                 ctypes.c_long(expected & 0xFFFFFFFF), ctypes.byref(ts), ctypes.c_void_p(0), ctypes.c_long(0))
    if r == 0:
        return True
    e = ctypes.get_errno()
    if e == errno.ETIMEDOUT:
        return False
    if e in (errno.EAGAIN, errno.EINTR):
        return True  # value already changed, or a signal: the caller re-checks
    raise OSError(e, f"futex wait: {os.strerror(e)}")


def futex_wake(addr: int, count: int) -> int:
    """Wakes up to count waiters on the u32 at addr; returns how many woke."""
    if _nr is None:
        raise OSError(errno.ENOSYS, f"futex syscall number unknown for {platform.machine()}")
    r = _syscall(ctypes.c_long(_nr), ctypes.c_void_p(addr), ctypes.c_long(FUTEX_WAKE), ctypes.c_long(count),
                 ctypes.c_void_p(0), ctypes.c_void_p(0), ctypes.c_long(0))
    return max(0, r)


FUTEX_WAKE_OP = 5
_FUTEX_OP_ADD = 1
_FUTEX_OP_CMP_EQ = 0


def futex_add(addr: int, delta: int) -> None:
    """Atomically adds delta (-2048..2047) to the u32 at addr, with a full
    barrier. Pure Python has no atomic read-modify-write; FUTEX_WAKE_OP does
    one on its second word in the kernel (and wakes nobody here). Used to
    announce futex sleeps in the daemon's wait file (docs/protocol.md §4.5)."""
    if _nr is None:
        raise OSError(errno.ENOSYS, f"futex syscall number unknown for {platform.machine()}")
    op = (_FUTEX_OP_ADD << 28) | (_FUTEX_OP_CMP_EQ << 24) | ((delta & 0xFFF) << 12)
    r = _syscall(ctypes.c_long(_nr), ctypes.c_void_p(addr), ctypes.c_long(FUTEX_WAKE_OP), ctypes.c_long(0),
                 ctypes.c_void_p(0), ctypes.c_void_p(addr), ctypes.c_long(op))
    if r < 0:
        e = ctypes.get_errno()
        raise OSError(e, f"futex wake-op: {os.strerror(e)}")

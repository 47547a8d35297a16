"""Rendezvous names of a daemon instance (protocol/fovea_names.h) and the
runtime folder resolution every Fovea program shares."""

from __future__ import annotations

import os
import re
import stat
from typing import Optional

from .errors import NoDaemonError, ProtocolError
from .protocol import constants as C

SHM_DIR = "/dev/shm"  # where glibc's shm_open keeps POSIX shared memory on Linux
SEGMENT_FILE = "segment"  # RUNTIME/segment: the name used when the canonical one was squatted


def fnv1a64(s: str) -> int:
    h = 0xCBF29CE484222325
    for b in s.encode("utf-8"):
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def normalize_dir(runtime_dir: str) -> str:
    """Trailing slashes off, as fovea_shm_name does."""
    while len(runtime_dir) > 1 and runtime_dir.endswith("/"):
        runtime_dir = runtime_dir[:-1]
    return runtime_dir


def shm_name(runtime_dir: str) -> str:
    """"/fovea." + 16 lowercase hex digits of FNV-1a-64 over the absolute folder path."""
    return "/fovea.%016x" % fnv1a64(normalize_dir(runtime_dir))


def default_runtime_dir() -> str:
    """$FOVEA_RUNTIME_DIR, else $XDG_RUNTIME_DIR/fovea, else /run/fovea."""
    env = os.environ.get("FOVEA_RUNTIME_DIR")
    if env:
        return env
    xdg = os.environ.get("XDG_RUNTIME_DIR")
    if xdg:
        return xdg + "/fovea"
    return "/run/fovea"


def resolve_runtime_dir(runtime_dir=None) -> str:
    """The absolute, symlink-free folder a client attaches to (like fovea_open)."""
    d = normalize_dir(os.fspath(runtime_dir) if runtime_dir else default_runtime_dir())
    try:
        return os.path.realpath(d, strict=True)
    except (OSError, TypeError):  # missing: keep the name, attach reports it
        return d


def control_path(runtime_dir: str) -> str:
    return runtime_dir + "/" + C.CONTROL_SOCKET


def folder_owner(runtime_dir: str) -> int:
    """The uid trusted to run the daemon: the runtime folder's owner, if
    nobody else may write there (like libfovea)."""
    try:
        st = os.stat(runtime_dir)
    except OSError as e:
        raise NoDaemonError(f"no daemon in {runtime_dir}: {e.strerror}") from None
    if not stat.S_ISDIR(st.st_mode):
        raise NoDaemonError(f"runtime folder {runtime_dir} is not a folder")
    if st.st_mode & 0o022:
        raise ProtocolError(f"runtime folder {runtime_dir} is writable by others (mode {st.st_mode & 0o7777:o}): "
                            "not trusted")
    return st.st_uid


def check_owner(st: os.stat_result, owner: int, what: str, runtime_dir: str) -> None:
    """Raises ProtocolError unless st is a regular file of owner that nobody else may write."""
    if not stat.S_ISREG(st.st_mode):
        raise ProtocolError(f"{what} is not a regular file")
    if st.st_uid not in (owner, 0):  # root may hold anything anyway
        raise ProtocolError(f"{what} belongs to uid {st.st_uid}, not to uid {owner} who owns {runtime_dir}: "
                            "not the daemon's (spoofed or squatted name)")
    if st.st_mode & 0o022:
        raise ProtocolError(f"{what} is writable by others (mode {st.st_mode & 0o7777:o}): not trusted")


def segment_name(runtime_dir: str, owner: int, canonical: Optional[str] = None) -> str:
    """The canonical name, unless the daemon found it squatted and wrote
    another to RUNTIME/segment (trusted only from the folder's owner).
    canonical: shm_name(runtime_dir), when the caller keeps it (a client's
    restart check asks every 200 ms)."""
    canonical = canonical or shm_name(runtime_dir)
    path = runtime_dir + "/" + SEGMENT_FILE
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC | os.O_NOFOLLOW)
    except OSError:
        return canonical
    try:
        check_owner(os.fstat(fd), owner, path, runtime_dir)
        name = os.read(fd, 64).decode("ascii", "replace").strip()
    except ProtocolError:
        return canonical
    finally:
        os.close(fd)
    if name == canonical or re.fullmatch(re.escape(canonical) + r"\.[0-9a-f]{16}", name):
        return name
    return canonical

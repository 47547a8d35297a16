"""Rendezvous names of a daemon instance (protocol/fovea_names.h) and the
runtime folder resolution every Fovea program shares."""

from __future__ import annotations

import os

from .protocol import constants as C

SHM_DIR = "/dev/shm"  # where glibc's shm_open keeps POSIX shared memory on Linux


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

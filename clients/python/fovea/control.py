"""The daemon's control socket: one JSON object per line each way.

Answers start with {"ok":true or {"ok":false,"error":...}. A connection's
subscriptions last while it is open, so the Client keeps one connection.
"""

from __future__ import annotations

import json
import socket
import struct
import time
from typing import Any, Dict, Optional

from .errors import DaemonError, FoveaTimeout, NoDaemonError, ProtocolError

MAX_ANSWER = 16 << 20  # the C client's bound too
ANSWER_TIMEOUT_S = 5.0


class ControlConnection:
    def __init__(self, path: str, owner: Optional[int] = None):
        """owner: the uid that must serve the socket (the runtime folder's owner)."""
        self.path = path
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            self.sock.connect(path)
        except OSError as e:
            self.sock.close()
            raise NoDaemonError(f"control socket {path}: {e.strerror or e}") from None
        if owner is not None:
            pid, uid, _ = struct.unpack("iII", self.sock.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, 12))
            if uid not in (owner, 0):  # root: the listener's creator under socket activation (systemd)
                self.sock.close()
                raise ProtocolError(f"control socket {path} is served by uid {uid} (pid {pid}), not by uid {owner} "
                                    "who owns the runtime folder")

    def close(self) -> None:
        self.sock.close()

    def roundtrip(self, line: str) -> str:
        """Sends one request line and returns the answer line (without newline)."""
        try:
            self.sock.sendall(line.encode("utf-8") + b"\n")
        except OSError as e:
            raise NoDaemonError(f"control socket send: {e.strerror or e}") from None
        buf = bytearray()
        deadline = time.monotonic() + ANSWER_TIMEOUT_S
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise FoveaTimeout(f"control socket: no answer within {ANSWER_TIMEOUT_S:g} s")
            self.sock.settimeout(left)
            try:
                chunk = self.sock.recv(65536)
            except socket.timeout:
                continue
            except OSError as e:
                raise NoDaemonError(f"control socket recv: {e.strerror or e}") from None
            if not chunk:
                raise NoDaemonError("control socket closed by the daemon")
            nl = chunk.find(b"\n")
            if nl >= 0:
                buf += chunk[:nl]
                return buf.decode("utf-8", "replace")
            buf += chunk
            if len(buf) > MAX_ANSWER:
                raise ProtocolError(f"control answer over {MAX_ANSWER >> 20} MiB")


def parse_answer(line: str) -> Dict[str, Any]:
    """The answer as a dict; DaemonError for {"ok":false}, ProtocolError for anything else."""
    try:
        ans = json.loads(line)
    except ValueError:
        raise ProtocolError(f"control answer is not JSON: {line[:200]!r}") from None
    if not isinstance(ans, dict) or not isinstance(ans.get("ok"), bool):
        raise ProtocolError(f"unexpected control answer: {line[:200]!r}")
    if not ans["ok"]:
        raise DaemonError(f"daemon: {ans.get('error', line[:200])}", ans)
    return ans

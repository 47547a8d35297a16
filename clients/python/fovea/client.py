"""fovea.Client: attach to a daemon's segment, talk to its control socket,
follow it across restarts (like libfovea's fovea_client)."""

from __future__ import annotations

import json
import os
import threading
import time
from typing import Any, Dict, List, Optional, Union

from . import protocol as P
from .control import ControlConnection, parse_answer
from .errors import ArgumentError, DaemonStaleError, FoveaError, FoveaTimeout, NoDaemonError
from .names import SHM_DIR, control_path, folder_owner, resolve_runtime_dir, segment_name, shm_name
from .segment import Segment
from .waitfile import WaitFile

CHECK_INTERVAL_NS = 200_000_000  # restart checks at most every 200 ms (unless the segment says CLOSED)
STALE_S = 1.0  # a heartbeat (every 100 ms) that stands still this long: the daemon is stale (FOVEA_STALE_MS)

Stream = Union[int, str]


class Client:
    """A client of one fovead instance, named by its runtime folder.

    runtime_dir None resolves like libfovea: $FOVEA_RUNTIME_DIR, else
    $XDG_RUNTIME_DIR/fovea, else /run/fovea. Raises NoDaemonError when no
    daemon runs there and ProtocolError when its segment does not validate.

    Threads: control(), subscribe() and unsubscribe() may be called from any
    thread; the client's readers (which follow restarts) belong to one thread
    at a time, as in libfovea.
    """

    def __init__(self, runtime_dir: Optional[str] = None):
        self.runtime_dir = resolve_runtime_dir(runtime_dir)
        self.owner = folder_owner(self.runtime_dir)  # the one uid trusted for segment and socket
        self._canonical = shm_name(self.runtime_dir)  # once: check_restart reuses it
        self.shm_name = segment_name(self.runtime_dir, self.owner, self._canonical)
        self._seg = self._attach()
        self.waits = WaitFile.open(self.runtime_dir, self._seg, self.owner)
        self._last_check_ns = time.monotonic_ns()
        self._ctl: Optional[ControlConnection] = None
        self._ctl_lock = threading.Lock()
        self._subscribed = set()  # stream names, redeclared (by name) after a daemon restart
        self._redeclare_pending = False
        self._hb = (None, 0, 0.0)  # (segment, heartbeat last seen, monotonic time it last changed)

    # ------------------------------------------------------------ lifecycle
    def close(self) -> None:
        with self._ctl_lock:
            if self._ctl:
                self._ctl.close()  # the daemon drops this client's declared needs
                self._ctl = None

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------- segment
    @property
    def generation(self) -> int:
        """Generation of the daemon currently attached (changes on restart)."""
        return self._seg.generation

    @property
    def segment(self) -> Segment:
        return self._seg

    def header(self) -> Dict[str, Any]:
        """A fresh decode of the segment header (streams, heartbeat, clock offset)."""
        self.check_restart()
        return self._seg.live_header()

    def stream(self, stream: Stream) -> int:
        """Stream id by name ("gaze", "gaze@hmd", ...) or checked id. Ids hold
        for one daemon generation; names across restarts."""
        seg = self._seg
        if isinstance(stream, bool) or not isinstance(stream, (int, str)):
            raise ArgumentError(f"stream must be a name or an id, not {stream!r}")
        if isinstance(stream, int):
            if 0 <= stream < seg.stream_count:
                return stream
            raise ArgumentError(f"no stream {stream} (the daemon has {seg.stream_count})")
        sid = seg.find(stream)
        if sid is not None:
            return sid
        names = ", ".join(seg.desc(i)["name"] for i in range(seg.stream_count))
        raise ArgumentError(f"no stream named {stream!r} (known: {names})")

    def streams(self) -> List[Dict[str, Any]]:
        """Every stream of the daemon, in id order: id, name, record_type,
        record_size, known_size (bytes a reader delivers: the known prefix of a
        longer record; 0 if unreadable), known (type known to this client),
        slot_count, active, published."""
        from .segment import known_size
        self.check_restart()
        out = []
        for i in range(self._seg.stream_count):
            d = self._seg.live_desc(i)
            out.append({"id": i, "name": d["name"], "record_type": d["record_type"],
                        "record_size": d["record_size"], "known_size": known_size(d),
                        "known": P.record_size(d["record_type"]) != 0, "slot_count": d["slot_count"],
                        "active": bool(d["flags"] & P.STREAM_ACTIVE), "published": d["write_seq"]})
        return out

    def reader(self, stream: Stream) -> "Reader":
        from .reader import Reader
        return Reader(self, self.stream(stream))

    def _attach(self) -> Segment:
        """The segment named now, refused while its daemon is still starting
        (as libfovea does): its control socket may not listen yet, so needs
        declared now would be lost."""
        seg = Segment(self.shm_name, self.owner, self.runtime_dir)
        if seg.state() == P.SHM_STATE_STARTING:
            raise NoDaemonError(f"daemon in {self.runtime_dir} is still starting")
        return seg

    def check_restart(self, force: bool = False) -> bool:
        """Reattaches if the daemon was replaced; cheap (one stat per 200 ms at
        most, unless the segment is marked closed). True if the generation changed."""
        now = time.monotonic_ns()
        closed = self._seg.state() == P.SHM_STATE_CLOSED
        if not force and not closed and now - self._last_check_ns < CHECK_INTERVAL_NS:
            return False
        self._last_check_ns = now
        if self._redeclare_pending:
            self._redeclare()
        try:
            self.owner = folder_owner(self.runtime_dir)
            self.shm_name = segment_name(self.runtime_dir, self.owner, self._canonical)
            st = os.stat(SHM_DIR + self.shm_name)
        except (OSError, FoveaError):
            return False  # gone and not back yet: keep the old mapping for now
        if st.st_ino == self._seg.ino and st.st_size >= self._seg.size and not self._seg.truncated():
            return False
        old = self._seg.generation
        try:
            seg = self._attach()
        except FoveaError:
            return False  # new daemon still initialising: try later
        self._seg = seg
        self.waits = WaitFile.open(self.runtime_dir, seg, self.owner)
        if seg.generation == old:
            return False
        self._redeclare_pending = True
        self._redeclare()
        return True

    def check_stale(self) -> None:
        """Raises DaemonStaleError when the heartbeat has not moved for STALE_S
        (a stopped or hung daemon); the next report comes STALE_S later."""
        seg, seen, changed = self._hb
        hb, now = self._seg.heartbeat_ns(), time.monotonic()
        if seg is not self._seg or hb != seen:
            self._hb = (self._seg, hb, now)
            return
        if now - changed >= STALE_S:
            self._hb = (seg, hb, now)
            pid = self._seg.live_header()["daemon_pid"]
            raise DaemonStaleError(f"daemon (pid {pid}) in {self.runtime_dir} is stale: its heartbeat has not moved "
                                   f"for {(now - changed) * 1000:.0f} ms (stopped or hung?)")

    # ------------------------------------------------------------- control
    def control(self, request: Dict[str, Any]) -> Dict[str, Any]:
        """Sends one request ({"cmd": "status"} ...) and returns the answer.
        Raises DaemonError when the daemon answers {"ok": false}."""
        if not isinstance(request, dict):
            raise ArgumentError("a control request is a dict like {'cmd': 'status'}")
        return parse_answer(self._request(json.dumps(request, separators=(",", ":"))))

    def subscribe(self, stream: Stream) -> Dict[str, Any]:
        """Declares the need for a derived stream; it lasts while this client is open."""
        return self._change(stream, True)

    def unsubscribe(self, stream: Stream) -> Dict[str, Any]:
        return self._change(stream, False)

    @property
    def subscribed(self) -> frozenset:
        """Names of the streams this client has declared a need for."""
        return frozenset(self._subscribed)

    def _change(self, stream: Stream, on: bool) -> Dict[str, Any]:
        self.check_restart()
        name = self._seg.desc(self.stream(stream))["name"]
        cmd = "subscribe" if on else "unsubscribe"
        ans = parse_answer(self._request(json.dumps({"cmd": cmd, "streams": [name]}, separators=(",", ":"))))
        if on:
            self._subscribed.add(name)
        else:
            self._subscribed.discard(name)
        return ans

    def _resubscribe_line(self) -> str:
        # By name: a restarted daemon's ids may differ.
        return json.dumps({"cmd": "subscribe", "streams": sorted(self._subscribed)}, separators=(",", ":"))

    def _connect(self) -> ControlConnection:
        ctl = ControlConnection(control_path(self.runtime_dir), self.owner)
        if self._subscribed:
            try:
                parse_answer(ctl.roundtrip(self._resubscribe_line()))
            except FoveaError:
                ctl.close()
                raise
        self._redeclare_pending = False
        return ctl

    def _redeclare(self) -> None:
        """After a restart: a fresh connection that redeclares the subscriptions.
        The new daemon maps its segment before it listens on its control socket,
        so this may fail at first: it is then retried on every restart check
        (every 200 ms of reader activity) until it succeeds."""
        with self._ctl_lock:
            if self._ctl:
                self._ctl.close()
                self._ctl = None
            if not self._subscribed:
                self._redeclare_pending = False
                return
            try:
                self._ctl = self._connect()
            except FoveaError:
                self._redeclare_pending = True

    def _request(self, line: str) -> str:
        with self._ctl_lock:
            for attempt in range(2):
                if self._ctl is None:
                    self._ctl = self._connect()
                try:
                    return self._ctl.roundtrip(line)
                except FoveaTimeout:
                    # A late answer would be read as the next one's: drop the
                    # connection; the subscriptions come back with the next.
                    self._ctl.close()
                    self._ctl = None
                    self._redeclare_pending = bool(self._subscribed)
                    raise
                except NoDaemonError:
                    self._ctl.close()  # stale connection (daemon restarted): reconnect once
                    self._ctl = None
                    if attempt == 1:
                        raise
            raise NoDaemonError("control socket: daemon not answering")  # pragma: no cover

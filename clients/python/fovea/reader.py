"""fovea.Reader: a cursor on one shared-memory ring (like libfovea's fovea_reader).

Batches are read with the seqlock vectorised over numpy views of the ring: all
lock words of the range, then all records, then all lock words again; a record
is good when both lock reads equal 2*seq+2. So a batch costs a few numpy
copies, not Python objects per record.
"""

from __future__ import annotations

import threading
import time
from typing import Optional, Tuple

import numpy as np

from . import native
from . import protocol as P
from .errors import NoDataError, ProtocolError
from .futex import futex_add, futex_wait, futex_wake
from .pacing import Pacing
from .segment import known_size

WAIT_SLICE_S = 0.2  # longest futex sleep: a daemon killed without waking us is noticed
WAKE_FANOUT = 2  # a woken reader wakes this many more (the writer wakes only a few)


T_HOST_OFFSET = P.RECORD_HEADER.offset("t_host_ns")


def _precise_timers() -> None:
    """A paced waiter's thread gets a 1 µs timer slack, as libfovea's does
    (the default 50 µs makes every timer wake-up late by that much)."""
    if getattr(_timer_slack, "set", False):
        return
    _timer_slack.set = True
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(29, ctypes.c_ulong(1000), 0, 0, 0)  # PR_SET_TIMERSLACK
    except (OSError, AttributeError):
        pass  # best effort: a failure only costs precision


_timer_slack = threading.local()


def _no_fence() -> None:
    """x86 keeps loads in order: the seqlock needs no fence there."""


class Reader:
    """Starts at the newest record: read_new() returns what is published after."""

    def __init__(self, client, stream_id: int):
        self._c = client
        self.name = client.segment.desc(stream_id)["name"]
        self._bind(stream_id)
        self.cursor = self._write_seq()
        self.lost = 0  # records lost over this reader's life (read_new's counts summed)
        self._pace = Pacing()
        self._paced = dict(waits=0, ready=0, caught=0, overslept=0, futex=0, poll_ns=0)

    def _bind(self, stream_id: int) -> None:
        """Caches the stream's ring geometry, validated at attach: the record
        path reads only lock words and records from shared memory."""
        seg = self._c.segment
        d = seg.desc(stream_id)
        # The seqlock needs its loads in order: free on x86, fences elsewhere.
        self._fence = native.fence if native.NEEDS_FENCE else _no_fence
        if native.NEEDS_FENCE and not native.available():
            raise ProtocolError("this CPU reorders loads: the seqlock read needs libfovea's fences "
                                "(set FOVEA_LIBRARY to libfovea.so)")
        size = known_size(d)
        if size == 0:
            raise ProtocolError(f"stream {stream_id} ({d['name']!r}) has {d['record_size']}-byte records of type "
                                f"{d['record_type']}, shorter than protocol 1.{P.PROTOCOL_MINOR}'s "
                                f"{P.record_size(d['record_type'])}")
        self.stream_id = stream_id
        self._seg = seg
        self.generation = seg.generation
        self.record_type = d["record_type"]
        # What this reader delivers: a later minor's longer records arrive as
        # their known prefix (the copy below takes only those bytes).
        self.record_size = size
        self.stream_record_size = d["record_size"]
        self.known = P.record_size(self.record_type) != 0
        self.slot_count = d["slot_count"]
        self.dtype = P.record_dtype(self.record_type, size)
        self._mask = self.slot_count - 1
        self._slot = d["slot_size"]
        self._ring = d["ring_offset"]
        self._locks = np.ndarray((self.slot_count,), np.uint64, buffer=seg.mm, offset=self._ring,
                                 strides=(self._slot,))
        # Records as opaque bytes: copying a void dtype is a memcpy per slot,
        # copying the nested structured dtype would go field by field.
        self._recs = np.ndarray((self.slot_count,), np.dtype((np.void, self.record_size)), buffer=seg.mm,
                                offset=self._ring + P.SLOT_HEADER_SIZE, strides=(self._slot,))
        self._ws = seg.write_seq_index(self.stream_id)
        self._nt = seg.notify_index(self.stream_id)
        self._notify_addr = seg.base_address + self._nt * 4
        self._waits = self._c.waits  # None: this reader does not announce its sleeps
        self._wait_addr = self._waits.address(stream_id) if self._waits else None

    def _write_seq(self) -> int:
        return self._seg.u64[self._ws]

    def _follow(self) -> None:
        """Follows a daemon restart: the new daemon's records start again at
        seq 0, and the stream is found again by its name."""
        self._c.check_restart()
        if self._c.segment is not self._seg:
            gen = self.generation
            sid = self._c.segment.find(self.name)
            if sid is None:
                raise NoDataError(f"stream {self.name!r} is gone (the daemon restarted without it)")
            self._bind(sid)
            if self.generation != gen:
                self.cursor = 0

    # ---------------------------------------------------------------- reads
    def latest(self, as_dict: bool = False):
        """The newest record (numpy structured scalar, or dict) and moves the cursor past it."""
        self._follow()
        u64, mm, size = self._seg.u64, self._seg.mm, self.record_size
        for _ in range(16):
            end = u64[self._ws]
            if end == 0:
                raise NoDataError(f"stream {self.name} has no record yet")
            off = self._ring + ((end - 1) & self._mask) * self._slot
            want = 2 * end  # 2 * (end - 1) + 2
            if u64[off // 8] != want:
                continue  # already overwritten by a newer record: take that one
            self._fence()
            raw = mm[off + 8: off + 8 + size]
            self._fence()
            if u64[off // 8] == want:
                self.cursor = end
                rec = np.frombuffer(raw, self.dtype)[0]
                if as_dict and not self.known:
                    raise ProtocolError(f"stream {self.name!r}: record type {self.record_type} has no dict form here")
                return P.decode(P.record_layout(self.record_type), raw) if as_dict else rec
        raise NoDataError(f"stream {self.name}: writer kept overtaking the read")

    def read_new(self, max_records: Optional[int] = None) -> Tuple[np.ndarray, int]:
        """Records published since the cursor, oldest first (at most max_records,
        default one ring), and how many were overwritten before they were read."""
        self._follow()
        end = self._write_seq()
        lost = 0
        if end - self.cursor > self.slot_count:  # fell behind by more than a ring
            lost += end - self.cursor - self.slot_count
            self.cursor = end - self.slot_count
        n = end - self.cursor
        if max_records is not None:
            n = min(n, max(0, int(max_records)))
        if n <= 0:
            self.lost += lost
            return np.empty(0, self.dtype), lost
        if n == 1:
            return self._read_one(lost)
        first = self.cursor & self._mask
        l1 = self._take(self._locks, first, n)
        self._fence()
        recs = self._take(self._recs, first, n)
        self._fence()
        l2 = self._take(self._locks, first, n)
        want = np.arange(2 * self.cursor + 2, 2 * (self.cursor + n) + 2, 2, dtype=np.uint64)
        good = (l1 == want) & (l2 == want)
        self.cursor += n
        bad = n - int(np.count_nonzero(good))
        if bad:
            recs = recs[good]
            lost += bad
        self.lost += lost
        return recs.view(self.dtype), lost

    def _read_one(self, lost: int) -> Tuple[np.ndarray, int]:
        """read_new of a single record (the common case for a reader that keeps
        up): the same seqlock with plain loads, no numpy temporaries."""
        seq = self.cursor
        off = self._ring + (seq & self._mask) * self._slot
        u64, want = self._seg.u64, 2 * seq + 2
        self.cursor = seq + 1
        if u64[off // 8] == want:
            self._fence()
            raw = self._seg.mm[off + 8: off + 8 + self.record_size]
            self._fence()
            if u64[off // 8] == want:
                self.lost += lost
                return np.frombuffer(raw, self.dtype), lost
        self.lost += lost + 1
        return np.empty(0, self.dtype), lost + 1

    def _take(self, view: np.ndarray, first: int, n: int) -> np.ndarray:
        """Copies n ring entries from index first, wrapping at the ring's end."""
        if first + n <= self.slot_count:
            return view[first:first + n].copy()
        return np.concatenate((view[first:], view[:first + n - self.slot_count]))

    # ---------------------------------------------------------------- waits
    def wait(self, timeout: Optional[float] = None) -> bool:
        """Blocks until a record newer than the cursor exists (True) or timeout
        seconds pass (False), sleeping in FUTEX_WAIT on the stream's notify word."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            self._follow()
            seen = self._seg.u32[self._nt]
            if self._write_seq() > self.cursor:
                return True
            left = WAIT_SLICE_S if deadline is None else deadline - time.monotonic()
            if left <= 0:
                return False
            self._c.check_stale()  # DaemonStaleError: the heartbeat stopped
            self._sleep(seen, min(left, WAIT_SLICE_S))
            if self._write_seq() > self.cursor:
                # Pass the wake-up on, as libfovea does: the writer wakes only
                # WAKE_FANOUT waiters, each woken one wakes as many more.
                if self._wait_addr is None or self._waits.count(self.stream_id) > 0:
                    futex_wake(self._notify_addr, WAKE_FANOUT)
                return True

    def _sleep(self, seen: int, timeout_s: float) -> None:
        """FUTEX_WAIT on notify, announced in the wait file first (§4.5) so
        the daemon wakes us; the announcement precedes the last look at
        write_seq (futex_add is a full barrier)."""
        if self._wait_addr is None:
            futex_wait(self._notify_addr, seen, timeout_s)
            return
        futex_add(self._wait_addr, 1)
        try:
            seen = self._seg.u32[self._nt]
            if self._write_seq() <= self.cursor:
                futex_wait(self._notify_addr, seen, timeout_s)
        finally:
            futex_add(self._wait_addr, -1)

    def wait_paced(self, timeout: Optional[float] = None) -> bool:
        """Same, paced (libfovea's fovea_wait_paced): from the record times it
        predicts when the next record is due, sleeps on a timer until a margin
        before that and polls from there, so no wake-up is owed to it; while
        the rate is unknown, after a pause or for a late record it waits on the
        futex as wait() does. paced_stats() tells what its calls did."""
        deadline = None if timeout is None else time.monotonic_ns() + int(timeout * 1e9)
        self._follow()
        self._learn_rate()
        if self._write_seq() > self.cursor:
            return self._count_wait("ready")  # just learnt
        p = self._pace
        if p.known() and not p.worth_polling():  # too uneven: the futex
            p.unpolled()
        elif p.known() and time.monotonic_ns() < p.give_up_ns():  # a record is due soon (not a pause)
            wake = p.wake_ns() if deadline is None else min(p.wake_ns(), deadline)
            now = time.monotonic_ns()
            if wake > now:
                _precise_timers()
                time.sleep((wake - now) * 1e-9)
                if self._write_seq() > self.cursor:
                    if deadline is None or wake < deadline:
                        p.overslept()
                    return self._paced_ok("overslept")
            until = p.give_up_ns() if deadline is None else min(p.give_up_ns(), deadline)
            u64, ws, cursor = self._seg.u64, self._ws, self.cursor
            t0 = time.monotonic_ns()
            got = bool(u64[ws] > cursor)
            while not got and time.monotonic_ns() < until:
                got = bool(u64[ws] > cursor)
            self._paced["poll_ns"] += time.monotonic_ns() - t0
            if got:
                p.caught()
                return self._paced_ok("caught")
            if deadline is not None and time.monotonic_ns() >= deadline:
                return False
        left = None if deadline is None else max(0.0, (deadline - time.monotonic_ns()) * 1e-9)
        return self.wait(left) and self._paced_ok("futex")

    def paced_stats(self) -> dict:
        """What wait_paced's calls did (fovea_wait_stats's fields)."""
        return dict(self._paced, period_ns=self._pace.period_ns, margin_ns=self._pace.margin_ns)

    def _paced_ok(self, how: str) -> bool:
        """A record came during the wait: learn its stamp, then count how."""
        self._learn_rate()
        return self._count_wait(how)

    def _count_wait(self, how: str) -> bool:
        self._paced[how] += 1
        self._paced["waits"] += 1
        return True

    def _learn_rate(self) -> None:
        """The newest record's seq and host time, from its slot (and the one
        before it while the rate is unknown, to learn it at once)."""
        end = self._write_seq()
        u64 = self._seg.u64
        for seq in range(end - 2 if end >= 2 and not self._pace.known() else end - 1, end):
            if seq < 0:
                continue
            off = self._ring + (seq & self._mask) * self._slot
            want = 2 * seq + 2
            if u64[off // 8] != want:
                continue
            self._fence()
            t = int(u64[(off + 8 + T_HOST_OFFSET) // 8])
            self._fence()
            if u64[off // 8] == want:
                self._pace.saw(seq, t)

    def wait_spin(self, timeout: Optional[float] = None) -> bool:
        """Same, busy-polling write_seq: lowest latency, burns a core."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            self._follow()
            u64, ws, cursor = self._seg.u64, self._ws, self.cursor
            for _ in range(4096):
                if u64[ws] > cursor:
                    return True
            self._c.check_stale()
            if deadline is not None and time.monotonic() >= deadline:
                return False

"""Paced waits (Reader.wait_paced), the rules of protocol/fovea_pacing.h
(libfovea's and the daemon's): from a stream's record times, when its next record
is due and how early to stop sleeping for it. Pure arithmetic on integers."""

from __future__ import annotations

MIN_MARGIN_NS = 20_000  # below this a timer wake-up is never on time
MAX_GAP_NS = 1_000_000_000  # a longer gap is a pause, not the rate
AVERAGE_STEPS = 16  # steps averaged for the period before the filter takes over
RELEARN_AFTER = 16  # records more than half a period off their slots in a row: a new clock
MAX_POLL_NS = 200_000  # a margin past this costs more than a futex wake


def _div(a: int, b: int) -> int:
    """C's integer division (towards zero), so both clients learn alike."""
    q = abs(a) // b
    return q if a >= 0 else -q


class Pacing:
    """Devices are clocked: record k comes at about t0 + k * period, each late
    by its own jitter. The first AVERAGE_STEPS steps give the period as a
    plain average; then an alpha-beta filter follows phase (1/8 of each
    error) and period (1/64), so one late record barely moves either. A
    record more than half a period off its slot (a stall's burst, a lost
    record) moves neither; RELEARN_AFTER of them in a row are a new clock."""

    def __init__(self) -> None:
        self.seq = None
        self.t = 0  # where record seq belongs on the device's clock
        self.first_seq = 0
        self.first_t = 0
        self.period_ns = 0
        self.margin_ns = 0
        self.off_slot = 0

    def saw(self, seq: int, t_ns: int) -> None:
        """The newest record is seq, stamped t_ns. A restart, time going back
        or a pause longer than MAX_GAP_NS starts the phase over."""
        if self.seq is not None and seq == self.seq:
            return
        if self.seq is None or seq < self.seq or t_ns <= self.t or t_ns - self.t > MAX_GAP_NS:
            self._start(seq, t_ns)
            return
        n = seq - self.seq
        if seq - self.first_seq <= AVERAGE_STEPS:
            self.period_ns = _div(t_ns - self.first_t, seq - self.first_seq)
            if not self.margin_ns:
                self.margin_ns = self._clamp(min(_div(self.period_ns, 8), MAX_POLL_NS))
            self.seq, self.t = seq, t_ns
            return
        err = t_ns - (self.t + n * self.period_ns)
        if abs(err) > _div(self.period_ns, 2):  # not evidence about the clock
            self.off_slot += 1
            if self.off_slot >= RELEARN_AFTER:
                self.period_ns = 0
                self._start(seq, t_ns)
                return
            self.t += n * self.period_ns
            self.seq = seq
            return
        self.off_slot = 0
        self.t += n * self.period_ns + _div(err, 8)
        self.period_ns += _div(err, 64 * n)
        if self.period_ns <= 0:
            self._start(seq, t_ns)
        self.seq = seq
        self.margin_ns = self._clamp(self.margin_ns)

    def _start(self, seq: int, t_ns: int) -> None:
        self.seq = self.first_seq = seq
        self.t = self.first_t = t_ns
        self.off_slot = 0  # "in a row" counts on one phase only
        if self.period_ns <= 0:
            self.period_ns = self.margin_ns = 0

    def known(self) -> bool:
        return self.period_ns > 0

    def due_ns(self) -> int:
        return self.t + self.period_ns

    def wake_ns(self) -> int:
        return self.due_ns() - self.margin_ns

    def give_up_ns(self) -> int:
        return self.due_ns() + max(self.margin_ns, _div(self.period_ns, 4))

    def overslept(self) -> None:
        self.margin_ns = self._clamp(self.margin_ns * 2)

    def caught(self) -> None:
        self.margin_ns = self._clamp(self.margin_ns - _div(self.margin_ns, 64))

    def worth_polling(self) -> bool:
        """The rate is known and the margin within MAX_POLL_NS: past it the records
        come too unevenly for polling to pay, and the reader waits on the futex."""
        return self.known() and self.margin_ns <= MAX_POLL_NS

    def unpolled(self) -> None:
        """A wait went to the futex because polling did not pay: creep back."""
        self.caught()

    def _clamp(self, m: int) -> int:
        hi = max(_div(self.period_ns, 2), MIN_MARGIN_NS)
        return min(max(m, MIN_MARGIN_NS), hi)

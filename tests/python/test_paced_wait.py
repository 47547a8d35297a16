"""Paced waits from the pure-Python client (Reader.wait_paced, as libfovea's
fovea_wait_paced): the rules on made-up times, the same expectations as
tests/clients/test_pacing.cpp, and a real fovead's stream read to the end."""

import numpy as np

import fovea
from fovea.pacing import MAX_POLL_NS, MIN_MARGIN_NS, RELEARN_AFTER, Pacing
from gaze_checks import assert_contiguous

US = 1000
PERIOD = 500 * US


def learnt(records=3):
    p = Pacing()
    for k in range(records):
        p.saw(k, k * PERIOD)
    return p


def test_two_records_tell_the_rate_and_the_first_margin():
    p = Pacing()
    p.saw(0, 0)
    assert not p.known()
    p.saw(1, PERIOD)
    assert p.period_ns == PERIOD and p.margin_ns == PERIOD // 8
    assert p.due_ns() == 2 * PERIOD and p.wake_ns() == 2 * PERIOD - PERIOD // 8


def test_skipped_late_paused_and_restarted_streams():
    p = learnt()
    p.saw(12, 12 * PERIOD)  # ten read at once
    assert p.period_ns == PERIOD and p.due_ns() == 13 * PERIOD
    q = learnt()
    q.saw(3, 2 * PERIOD + 2_000_000_000)  # a 2 s pause is not a rate
    assert q.period_ns == PERIOD
    q.saw(0, 5_000_000_000)  # a restarted daemon
    assert q.period_ns == PERIOD and q.due_ns() == 5_000_000_000 + PERIOD


def test_past_the_averaging_steps_a_late_record_moves_phase_and_period_little():
    p = learnt(20)
    p.saw(20, 20 * PERIOD + 200 * US)
    assert p.period_ns == PERIOD + 200 * US // 64
    assert p.due_ns() == 20 * PERIOD + 200 * US // 8 + PERIOD + 200 * US // 64


def test_a_stall_and_its_burst_leave_the_clock_alone():
    p = learnt(100)
    resumed = 100 * PERIOD + 50_000 * US  # 50 ms stall; the backlog comes at once
    p.saw(100, resumed)
    for k in range(133, 200, 33):
        p.saw(k, resumed + (k - 100) * 2 * US)
    for k in range(210, 220):
        p.saw(k, k * PERIOD)
    assert p.period_ns == PERIOD and p.due_ns() == 220 * PERIOD


def test_a_slower_clock_is_learnt_again_after_sixteen_records_off_their_slots():
    p = learnt(20)
    t, k = 19 * PERIOD, 20
    for _ in range(RELEARN_AFTER - 1):
        t += 2 * PERIOD
        p.saw(k, t)
        k += 1
    assert p.period_ns == PERIOD
    t += 2 * PERIOD
    p.saw(k, t)
    assert not p.known()
    for k in range(k + 1, k + 3):
        t += 2 * PERIOD
        p.saw(k, t)
    assert p.period_ns == 2 * PERIOD and p.due_ns() == t + 2 * PERIOD


def test_a_jittery_clocked_stream_keeps_its_schedule():
    p = Pacing()
    for k in range(400):
        p.saw(k, k * PERIOD + (200 * US if k % 2 else 0))
    assert abs(p.period_ns - PERIOD) < 0.01 * PERIOD
    assert 400 * PERIOD + 50 * US <= p.due_ns() <= 400 * PERIOD + 150 * US


def test_a_margin_past_200_us_is_not_worth_polling_until_it_shrinks_back():
    p = learnt()
    assert p.worth_polling()
    p.overslept()
    p.overslept()
    assert not p.worth_polling()
    waits = 0
    while not p.worth_polling() and waits < 100:
        p.unpolled()
        waits += 1
    assert waits == 15
    q = Pacing()
    q.saw(0, 0)
    q.saw(1, 4_000 * US)  # 250 Hz: period/8 would be 500 us
    assert q.margin_ns == MAX_POLL_NS and q.worth_polling()


def test_the_margin_doubles_on_oversleep_and_creeps_back():
    p = learnt()
    m0 = p.margin_ns
    p.overslept()
    assert p.margin_ns == 2 * m0
    for _ in range(10):
        p.overslept()
    assert p.margin_ns == PERIOD // 2
    assert p.give_up_ns() == p.due_ns() + PERIOD // 2
    q = learnt()
    q.caught()
    assert q.margin_ns == m0 - m0 // 64
    for _ in range(1000):
        q.caught()
    assert q.margin_ns == MIN_MARGIN_NS
    assert q.give_up_ns() == q.due_ns() + PERIOD // 4


def test_a_paced_reader_gets_every_record_of_a_500_hz_stream(fovead, runtime_dir):
    fovead()
    with fovea.Client(str(runtime_dir)) as c:
        r = c.reader("gaze")
        got = []
        for _ in range(400):
            assert r.wait_paced(timeout=2.0), "no record within 2 s"
            recs, lost = r.read_new()
            assert lost == 0
            got.append(recs)
        st = r.paced_stats()
    recs = np.concatenate(got)
    assert_contiguous(recs, "paced gaze")
    assert st["waits"] == 400
    assert st["ready"] + st["caught"] + st["overslept"] + st["futex"] == 400
    # The period comes from the daemon's read stamps of a 500 Hz tracker.
    assert 1_000_000 < st["period_ns"] < 4_000_000, st
    assert MIN_MARGIN_NS <= st["margin_ns"] <= st["period_ns"] // 2

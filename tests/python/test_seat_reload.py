"""A reload while the motion seat is away from neutral: fovead brings it home
first (up to exit_timeout_s) and keeps its heartbeat going meanwhile, so
shared-memory readers never judge it stale (and systemd's watchdog is
pinged). Real fovead, the synthetic seat, a real control socket."""

import threading
import time

import fovea
from fovea.command import CommandChannel
from test_seat import CONFIG as SEAT_CONFIG, keep_until, seat_up

# test_seat's seat at 6 °/s: the way home from 12° takes about 2 s, twice the
# readers' stale limit (1 s).
CONFIG = (SEAT_CONFIG.format(access="").replace("pitch_rate_dps = 60", "pitch_rate_dps = 6")
          .replace("roll_rate_dps = 60", "roll_rate_dps = 6") + "exit_timeout_s = 8\n")
assert "pitch_rate_dps = 6\n" in CONFIG and "roll_rate_dps = 6\n" in CONFIG


def test_a_reload_that_waits_for_the_seat_keeps_the_heartbeat(fovead, runtime_dir):
    d = fovead(CONFIG)
    with fovea.Client(str(runtime_dir)) as c:
        assert seat_up(c)
        r = c.reader("seat.state")
        pitch = lambda: r.latest(as_dict=True)["pitch_deg"]
        with CommandChannel(runtime_dir) as ch:
            assert ch.move("seat", 12.0, 0.0).accepted
            assert keep_until(ch, lambda: pitch() > 11.5, timeout=10), pitch()
        answer = {}
        reload = threading.Thread(target=lambda: answer.update(fovea.Client(str(runtime_dir)).control(
            {"cmd": "reload"})))
        reload.start()
        stale = None
        while reload.is_alive():
            try:
                c.check_stale()
            except fovea.DaemonStaleError as e:
                stale = e
                break
            time.sleep(0.02)
        reload.join(30)
        assert stale is None, f"during the reload: {stale}"
        assert answer.get("ok") is True, answer
        assert abs(pitch()) < 0.5, "the reload brought the seat home before it swapped the devices"
    assert d.proc.poll() is None

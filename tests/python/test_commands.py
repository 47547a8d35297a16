"""The Python command channel against a real fovead and its synthetic actuator:
accepted, clamped and refused answers, and the plant reaching the target
(read back from the actuator's state stream through the control socket's
stream table and the raw segment, since the state record is new in 1.1)."""
import mmap
import os
import struct
import time

import pytest

import fovea
from fovea.command import ACCEPTED, CLAMPED, REFUSED, CommandChannel

CONFIG = """[udp]
enabled = false

[[device]]
name = "arm"
driver = "synthetic_actuator"
rate_hz = 500
axes = [{name = "pitch", min = -20, max = 20, max_rate = 80}, {name = "yaw", min = -10, max = 10, max_rate = 80}]
"""


def latest_state(runtime_dir, stream_id):
    """Newest actuator state record (position[0..2], command_seq) via the seqlock rule of protocol.md."""
    fd = os.open("/dev/shm" + fovea.shm_name(str(runtime_dir)), os.O_RDONLY)
    try:
        m = mmap.mmap(fd, 0, prot=mmap.PROT_READ)
    finally:
        os.close(fd)
    stream_count = struct.unpack_from("<I", m, 60)[0]
    if stream_id < stream_count:
        desc = 104 + 96 * stream_id
    else:  # protocol 1.1: the stream table past the inline descriptors
        table, desc_size = struct.unpack_from("<QI", m, 80)
        desc = table + (stream_id - stream_count) * desc_size
    record_size, slot_size, slot_count = struct.unpack_from("<III", m, desc + 8)
    ring, write_seq = struct.unpack_from("<QQ", m, desc + 24)
    assert record_size == 144
    seq = write_seq - 1
    slot = ring + (seq % slot_count) * slot_size
    for _ in range(100):
        lock1 = struct.unpack_from("<Q", m, slot)[0]
        rec = m[slot + 8:slot + 8 + record_size]
        lock2 = struct.unpack_from("<Q", m, slot)[0]
        if lock1 == lock2 == 2 * seq + 2:
            break
    command_seq = struct.unpack_from("<Q", rec, 40)[0]
    pos = struct.unpack_from("<2f", rec, 48)
    m.close()
    return pos, command_seq


def wait_until(pred, timeout=4.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.01)
    return pred()


def test_set_target_clamp_and_refusals(fovead, runtime_dir):
    d = fovead(CONFIG)
    with fovea.Client(str(runtime_dir)) as c:
        streams = c.control({"cmd": "streams"})["streams"]
        assert wait_until(lambda: c.control({"cmd": "devices"})["devices"][0]["state"] == "streaming")
    sid = next(s["id"] for s in streams if s["name"] == "actuator.state@arm")
    with CommandChannel(runtime_dir) as ch:
        r = ch.set_target("arm", [5.0, -4.0])
        assert r.status == ACCEPTED and r.accepted and r.applied == (5.0, -4.0), r
        assert wait_until(lambda: latest_state(runtime_dir, sid)[1] == r.command_seq
                          and abs(latest_state(runtime_dir, sid)[0][0] - 5.0) < 1e-3)
        r = ch.set_target("arm", [5.0, 40.0])
        assert r.status == CLAMPED and r.applied == (5.0, 10.0) and "yaw 40 -> 10" in r.reason, r
        assert wait_until(lambda: abs(latest_state(runtime_dir, sid)[0][1] - 10.0) < 1e-3)
        before = latest_state(runtime_dir, sid)[1]
        r = ch.set_target("nope", [1.0])
        assert r.status == REFUSED and r.error == "unknown_device" and 'no device named "nope"' in r.reason
        r = ch.set_target("arm", [1.0])
        assert r.refused and r.error == "malformed" and "needs 2 value(s) (pitch, yaw), got 1" in r.reason
        assert latest_state(runtime_dir, sid)[1] == before, "a refused command changes nothing"
        with pytest.raises(fovea.ArgumentError):
            ch.set_target("arm", [float("nan"), 0.0])
        assert ch.stop("arm").accepted
        assert ch.neutral("arm").accepted
        assert ch.release("arm").accepted

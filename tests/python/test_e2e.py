"""The Python client against a real fovead with the scripted synthetic tracker:
shared memory and UDP data match the script, sequences are contiguous, slow
readers lose records without slowing the writer, restarts are followed, and
bad input is refused without disturbing well-behaved clients."""

import json
import signal
import socket
import struct
import threading
import time

import numpy as np
import pytest

import fovea
import fovea.protocol as P
from conftest import FOVEAD, scripted_config, wait_until
from gaze_checks import DWELL_TOL, assert_contiguous, assert_follows_script, left, nearest_target, target_distance


def collect(readers, seconds):
    """Reads every reader until seconds pass; returns [(batch, lost)] per reader."""
    parts = [[] for _ in readers]
    lost = [0] * len(readers)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        readers[0].wait(0.2)
        for i, r in enumerate(readers):
            b, n = r.read_new()
            parts[i].append(b)
            lost[i] += n
    return [(np.concatenate(p), n) for p, n in zip(parts, lost)]


def test_shm_raw_and_filtered_follow_the_script(fovead, runtime_dir):
    fovead()
    with fovea.Client(str(runtime_dir)) as c:
        assert c.subscribe("gaze.filtered")["subscribed"] == ["gaze.filtered"]
        raw_r, filt_r = c.reader("gaze"), c.reader("gaze.filtered")
        (raw, raw_lost), (filt, filt_lost) = collect([raw_r, filt_r], 1.4)

    assert raw_lost == 0 and filt_lost == 0
    assert_contiguous(raw, "raw gaze")
    assert_contiguous(filt, "filtered gaze")
    assert np.all(raw["h"]["type"] == P.REC_GAZE) and np.all(filt["h"]["type"] == P.REC_GAZE_FILTERED)
    assert len(raw) > 400, f"{len(raw)} raw samples in 1.4 s at 500 Hz"
    assert_follows_script(raw, "raw gaze")
    assert_follows_script(filt, "filtered gaze", min_at_target=0.5)

    # Each filtered record comes from the raw record its source_seq names.
    idx = np.searchsorted(raw["h"]["seq"], filt["source_seq"])
    inside = idx < len(raw)
    idx, f_in = idx[inside], filt[inside]
    assert len(idx) > 300
    assert np.array_equal(raw["h"]["seq"][idx], f_in["source_seq"])
    assert np.array_equal(raw["h"]["t_device_ns"][idx], f_in["h"]["t_device_ns"])
    rx, _ = left(raw[idx])
    fx, fy = left(f_in)
    # The filter smooths saccades (it is not a copy) ...
    assert np.max(np.abs(fx - rx)) > 0.02
    # ... and settles on the target once the raw gaze has dwelt there 100 ms (50 samples).
    rxa, rya = left(raw)
    settled = np.convolve(target_distance(rxa, rya) < DWELL_TOL, np.ones(50), "full")[: len(raw)] == 50
    same_target = np.concatenate(([False], nearest_target(rxa[1:], rya[1:]) == nearest_target(rxa[:-1], rya[:-1])))
    s = settled[idx] & same_target[idx]
    assert s.sum() > 100
    err = target_distance(fx[s], fy[s])
    assert np.all(err < DWELL_TOL), f"filtered gaze {err.max():.4f} from the target after a 100 ms dwell"


def test_latest_and_device_status(fovead, runtime_dir):
    fovead()
    with fovea.Client(str(runtime_dir)) as c:
        h = c.header()
        assert h["version"] == P.PROTOCOL_VERSION and h["generation"] == c.generation
        assert h["daemon_pid"] > 0 and h["realtime_offset_ns"] != 0
        st = c.reader("status").latest(as_dict=True)
        assert st["name"] == "scripted" and st["state"] == P.DEV_STREAMING
        assert st["nominal_rate_hz"] == 500.0 and st["capabilities"] & P.CAP_GAZE
        r = c.reader("gaze")
        assert r.wait(1.0)
        g = r.latest()
        assert g["h"]["seq"] == r.cursor - 1
        x, y = g["eye"][0]["x_norm"], g["eye"][0]["y_norm"]
        assert target_distance(np.array([x]), np.array([y]))[0] < 0.3
        # latest() moved the cursor: nothing older comes back.
        b, _ = r.read_new()
        assert len(b) == 0 or b["h"]["seq"][0] == g["h"]["seq"] + 1
        with pytest.raises(fovea.NoDataError):
            c.reader("head").latest()  # no head tracker configured


def test_wait_sleeps_instead_of_spinning(fovead, runtime_dir):
    fovead()
    with fovea.Client(str(runtime_dir)) as c:
        r = c.reader("head")  # never published: the wait must time out
        cpu0, t0 = time.process_time(), time.monotonic()
        assert r.wait(0.6) is False
        cpu, wall = time.process_time() - cpu0, time.monotonic() - t0
        assert wall >= 0.6
        assert cpu < 0.25 * wall, f"wait() used {cpu:.3f} s of CPU in {wall:.3f} s: it spins"
        assert r.wait_spin(0.05) is False
        g = c.reader("gaze")
        assert g.wait(1.0) and g.wait_spin(1.0)


def test_udp_matches_shm(fovead, runtime_dir):
    d = fovead()
    with fovea.Client(str(runtime_dir)) as c, \
            fovea.UdpSubscriber("127.0.0.1", d.udp_port, ["gaze", "gaze.filtered"], batch=4) as u:
        shm = c.reader("gaze")
        got = {P.STREAM_GAZE: [], P.STREAM_GAZE_FILTERED: []}
        deadline = time.monotonic() + 1.4
        while time.monotonic() < deadline:
            sid, recs = u.recv(1.0)
            assert len(recs) <= 4
            got[sid].append(recs)
        time.sleep(0.05)
        shm_batch, shm_lost = shm.read_new()
    assert u.lost == 0
    raw, filt = (np.concatenate(got[s]) for s in (P.STREAM_GAZE, P.STREAM_GAZE_FILTERED))
    assert_contiguous(raw, "udp raw gaze")
    assert_contiguous(filt, "udp filtered gaze")
    assert_follows_script(raw, "udp raw gaze")
    assert_follows_script(filt, "udp filtered gaze", min_at_target=0.5)
    # The same seq carries the same bytes over UDP and shared memory.
    assert shm_lost == 0
    common, iu, ish = np.intersect1d(raw["h"]["seq"], shm_batch["h"]["seq"], return_indices=True)
    assert len(common) > 300
    assert raw[iu].tobytes() == shm_batch[ish].tobytes()
    # fovead timed every datagram it sent (status.udp, docs/protocol.md §6).
    # Once the subscriber is gone and two status reads agree, nothing is in flight.
    with fovea.Client(str(runtime_dir)) as c:
        reads = [c.control({"cmd": "status"})["udp"]]

        def settled():
            reads.append(c.control({"cmd": "status"})["udp"])
            a, b = reads[-2:]
            return b["subscribers"] == 0 and a["datagrams_sent"] == b["datagrams_sent"]

        assert wait_until(settled, timeout=10, step=0.05), reads[-1]
        udp = reads[-1]
    assert sum(n for _, n in udp["send_lag_hist"]) == udp["datagrams_sent"] > 300 / 4
    assert sum(n for _, n in udp["wake_lag_hist"]) > 0
    assert all(upper > 0 for upper, _ in udp["send_lag_hist"] + udp["wake_lag_hist"])


def test_slow_reader_loses_records_while_the_writer_keeps_its_rate(fovead, runtime_dir):
    rate = 8000
    fovead(scripted_config(rate_hz=rate))
    with fovea.Client(str(runtime_dir)) as c:
        r = c.reader("gaze")
        start = r.cursor
        slots = c.segment.desc(0)["slot_count"]
        # A reader that stops reading until the writer has lapped it by more
        # than a ring: the writer did not wait for it (no rate is asserted).
        write_seq = lambda: c.header()["streams"][0]["write_seq"]
        assert wait_until(lambda: write_seq() >= start + slots + 2000, timeout=30), \
            f"the writer did not lap a reader that stopped reading: {write_seq() - start} records"
        end = write_seq()
        batch, lost = r.read_new()
    assert lost >= end - start - slots, "what a ring older than the newest was overwritten is lost"
    # Every record from the reader's start to the cursor is delivered or counted lost, once.
    assert len(batch) + lost == r.cursor - start
    assert int(batch["h"]["seq"][0]) == start + lost
    assert len(batch) <= slots
    assert_contiguous(batch, "what the slow reader still got")
    assert batch["h"]["seq"][-1] == r.cursor - 1
    assert r.cursor >= end


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["sigterm", "sigkill"])
def test_reader_follows_a_daemon_restart(fovead, runtime_dir, sig):
    d1 = fovead()
    with fovea.Client(str(runtime_dir)) as c:
        c.subscribe("gaze.filtered")
        r = c.reader("gaze.filtered")
        assert r.wait(1.0)
        r.read_new()
        gen1 = c.generation
        d1.stop(sig)
        d2 = fovead()
        deadline = time.monotonic() + 5
        while c.generation == gen1 and time.monotonic() < deadline:
            r.wait(0.5)
        assert c.generation != gen1, "the client did not notice the new daemon"
        assert c.generation == d2.status["daemon"]["generation"]
        assert r.generation == c.generation
        # The subscription was redeclared to the new daemon, so filtered gaze flows again,
        # and the cursor restarted at the new daemon's first record.
        batches = []
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            if r.wait(0.2):
                batches.append(r.read_new()[0])
        assert batches, "no filtered gaze from the new daemon: subscription not redeclared?"
        batch = np.concatenate(batches)
        assert len(batch) > 100
        assert batch["h"]["seq"][0] == 0
        assert_contiguous(batch, "filtered gaze after the restart")
        streams = {s["name"]: s for s in c.control({"cmd": "streams"})["streams"]}
        assert streams["gaze.filtered"]["demand"] == 1 and streams["gaze.filtered"]["active"]


def test_malformed_datagrams_and_control_lines_leave_good_clients_alone(fovead, runtime_dir):
    d = fovead()
    received, errors = [], []

    def listen(u, stop):
        try:
            while not stop.is_set():
                received.append(u.recv(1.0)[1])
        except Exception as e:  # surfaced by the assertions below
            errors.append(e)

    with fovea.Client(str(runtime_dir)) as c, \
            fovea.UdpSubscriber("127.0.0.1", d.udp_port, ["gaze"]) as u:
        stop = threading.Event()
        t = threading.Thread(target=listen, args=(u, stop))
        t.start()
        shm = c.reader("gaze")
        bad0 = c.control({"cmd": "status"})["udp"]["bad_datagrams"]

        hdr = struct.Struct(P.DGRAM_HEADER.fmt)
        good_sub = struct.Struct(P.SUBSCRIBE_BODY.fmt).pack(1, 0, 1, 5000, 7)

        def h(kind, magic=P.DGRAM_MAGIC, version=P.PROTOCOL_VERSION, minor=0):
            return hdr.pack(magic, version, minor, kind, 5 if minor else 0, 0, 0, 0, 0, 0, 0)

        def sub_1_1(*ids, count=None):  # a 1.1 subscription naming ids
            ext = struct.pack("<II", len(ids) if count is None else count, 0) + struct.pack(f"<{len(ids)}I", *ids)
            return h(P.DGRAM_SUBSCRIBE, minor=1) + struct.pack("<IIIIQ", 0, 0, 1, 5000, 10) + ext

        # (datagram, expected ERROR status or None for silence, counted as bad)
        cases = [
            (b"\x01\x02\x03", None, True),                                     # runt
            (h(P.DGRAM_SUBSCRIBE, magic=0x12345678) + good_sub, None, True),   # not ours
            (h(P.DGRAM_SUBSCRIBE, version=99) + good_sub, None, True),         # other protocol
            (h(P.DGRAM_SUBSCRIBE) + good_sub[:10], None, True),  # short body: an error (56 B) would outgrow it
            (h(P.DGRAM_SUBSCRIBE) + good_sub[:16], P.DGRAM_EBADREQUEST, True),  # short body, 56 bytes
            (h(P.DGRAM_SUBSCRIBE) + good_sub + b"x" * 3000, P.DGRAM_EBADREQUEST, True),  # oversized
            (h(99), None, True),                                                # unknown kind, bare header
            (h(99) + bytes(16), P.DGRAM_EBADREQUEST, True),                     # unknown kind, 56 bytes
            (h(P.DGRAM_DATA) + bytes(136), P.DGRAM_EBADREQUEST, True),          # data to the daemon
            (h(P.DGRAM_SUBSCRIBE) + struct.pack("<IIIIQ", 0, 0, 1, 5000, 8), P.DGRAM_EBADSTREAM, False),
            (h(P.DGRAM_SUBSCRIBE) + struct.pack("<IIIIQ", 1 << 12, 0, 1, 5000, 9), P.DGRAM_EBADSTREAM, False),
            (sub_1_1(0, 4000), P.DGRAM_EBADSTREAM, False),                      # 1.1: no stream 4000
            (sub_1_1(0, count=50), P.DGRAM_EBADREQUEST, True),                  # 1.1: ids missing
            (h(P.DGRAM_SUBSCRIBE, minor=1) + good_sub, P.DGRAM_EBADREQUEST, True),  # 1.1: no extension
            (bytes(range(256)) * 4, None, True),                                # noise
        ]
        evil = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        evil.settimeout(0.3)
        evil.connect(("127.0.0.1", d.udp_port))
        for dgram, want_status, _ in cases:
            evil.send(dgram)
            if want_status is None:
                with pytest.raises(socket.timeout):
                    evil.recv(2048)
            else:
                ans = P.decode_datagram(evil.recv(2048))
                assert ans["header"]["kind"] == P.DGRAM_ERROR and ans["ack"]["status"] == want_status, (dgram[:48], ans)
        evil.close()

        # Garbage on the control socket: one error answer per line, the session stays usable.
        ctl = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        ctl.connect(str(runtime_dir / "control"))
        ctl.settimeout(5)
        lines = [b"not json", b"[1,2,3]", b'{"cmd":5}', b'{"nocmd":1}', b'{"cmd":"launch"}',
                 b'{"cmd":"subscribe"}', b'{"cmd":"subscribe","streams":["bogus"]}',
                 b'{"cmd":"subscribe","streams":[99]}', b'{"cmd":"subscribe","streams":[-1]}',
                 b"\xff\xfe\x00\x01", b'{"cmd":"' + b"a" * 100_000 + b'"}', b"   ", b'{"cmd":"ping"}']
        ctl.sendall(b"\n".join(lines) + b"\n")
        answers = []
        buf = b""
        while len(answers) < len(lines) - 1:  # the blank line gets no answer
            chunk = ctl.recv(65536)
            assert chunk, f"daemon closed the control connection after {answers}"
            buf += chunk
            *done, buf = buf.split(b"\n")
            answers += [json.loads(a) for a in done]
        ctl.close()
        assert [a["ok"] for a in answers] == [False] * (len(lines) - 2) + [True], answers
        assert all(a["error"] for a in answers[:-1])
        assert "longer than" in answers[-2]["error"]
        with pytest.raises(fovea.DaemonError, match="unknown cmd"):
            c.control({"cmd": "launch"})

        udp = c.control({"cmd": "status"})["udp"]
        time.sleep(0.3)
        stop.set()
        t.join()
        shm_batch, shm_lost = shm.read_new()

    assert not errors, errors
    assert udp["bad_datagrams"] - bad0 == sum(1 for *_, bad in cases if bad)
    assert udp["subscribers"] == 1  # the refused subscriptions did not take a slot
    assert u.lost == 0 and shm_lost == 0
    batch = np.concatenate(received)
    assert_contiguous(batch, "the well-behaved UDP subscriber's gaze")
    assert_contiguous(shm_batch, "the well-behaved shm reader's gaze")
    assert len(batch) > 200


@pytest.mark.parametrize("body,key,line", [
    ('[udp]\nport = 0\n\n[[device]]\ndriver = "synthetic"\nrat = 500\n', "rat", 6),
    ('[udp]\nport = "4747"\n', "port", 2),
    ('[screen]\nwidth_px = true\n', "width_px", 2),
    ('colour = "blue"\n', "colour", 1),
], ids=["unknown-device-key", "port-string", "width-bool", "unknown-top-key"])
def test_bad_config_exits_2_naming_file_line_and_key(tmp_path, body, key, line):
    if not FOVEAD.exists():
        pytest.skip(f"{FOVEAD} not built")
    cfg = tmp_path / "bad.toml"
    cfg.write_text(body)
    import subprocess
    p = subprocess.run([str(FOVEAD), "--config", str(cfg), "--runtime-dir", str(tmp_path / "run")],
                       capture_output=True, text=True, timeout=10)
    assert p.returncode == 2, p.stderr
    assert f"{cfg}:{line}:" in p.stderr and f"'{key}'" in p.stderr, p.stderr


WAITER = r"""
import sys, time, json, fovea
r = fovea.Client(sys.argv[1]).reader("gaze")
wakes = records = 0
end = time.monotonic() + 20
while records < 40 and time.monotonic() < end:
    if r.wait(1.0):
        b, _ = r.read_new()
        wakes += len(b) > 0
        records += len(b)
print(json.dumps({"wakes": wakes, "records": records}))
"""


def test_many_waiting_readers_are_all_woken_by_the_wake_chain(fovead, runtime_dir):
    """The writer wakes only two waiters; every woken reader passes the wake on,
    so each reader wakes once per record (20 Hz: 50 ms apart). Were the chain
    broken, the writer's two wakes would rotate through the eight readers: each
    would wake about every fourth record (or at the end of its 200 ms wait
    slice) and read about four at a time."""
    import subprocess
    import sys
    fovead(scripted_config(rate_hz=20))
    procs = [subprocess.Popen([sys.executable, "-c", WAITER, str(runtime_dir)], stdout=subprocess.PIPE, text=True)
             for _ in range(8)]
    results = [json.loads(p.communicate(timeout=60)[0]) for p in procs]
    assert all(res["records"] >= 40 for res in results), results
    # A host stall may let two records pile up for a reader now and then; a broken chain makes it the rule.
    assert all(res["wakes"] >= 0.75 * res["records"] for res in results), f"readers were not woken per record: {results}"

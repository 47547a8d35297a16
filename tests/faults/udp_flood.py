"""A bounded UDP flood on loopback (garbage and forged subscribes at a fixed
rate) while a shared-memory reader and a UDP subscriber read gaze: the data
path's inter-record gaps (p99) and losses with and without the flood."""

import os
import socket
import struct
import threading
import time

import fovea
import fovea.protocol as P
from faultlib import daemon, emit, pct, synthetic_config

RATE, SECONDS, FLOOD_PPS = 1000, 3.0, 20000


def flood(port, stop, sent):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    hdr = struct.Struct(P.DGRAM_HEADER.fmt)
    sub = hdr.pack(P.DGRAM_MAGIC, 1, 0, P.DGRAM_SUBSCRIBE, 0, 0, 0, 0, 0, 0, 0) + struct.pack("<IIIIQ", 1, 0, 1, 60000, 1)
    junk = [os.urandom(64), os.urandom(1200), sub[:-3], hdr.pack(P.DGRAM_MAGIC, 1, 0, 99, 0, 0, 0, 0, 0, 0, 0)]
    period, t_next, i = 1.0 / FLOOD_PPS, time.monotonic(), 0
    while not stop.is_set():
        s.sendto(junk[i % len(junk)], ("127.0.0.1", port))
        i += 1
        t_next += period
        delay = t_next - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    sent.append(i)


def measure(d, flooding):
    r = fovea.Client(str(d.runtime)).reader("gaze")
    u = fovea.UdpSubscriber(port=d.status["udp"]["port"], streams=["gaze"])
    stop, sent = threading.Event(), []
    th = threading.Thread(target=flood, args=(d.status["udp"]["port"], stop, sent)) if flooding else None
    if th:
        th.start()
    shm_t, udp_n, lost_shm = [], 0, 0
    t_end = time.monotonic() + SECONDS
    r.read_new()

    def udp_loop():
        nonlocal udp_n
        while time.monotonic() < t_end:
            try:
                udp_n += len(u.recv(timeout=0.5)[1])
            except fovea.FoveaError:
                pass
    ut = threading.Thread(target=udp_loop)
    ut.start()
    while time.monotonic() < t_end:
        if r.wait(0.2):
            recs, lost = r.read_new()
            lost_shm += lost
            shm_t += [int(x) for x in recs["h"]["t_host_ns"]]
    ut.join()
    stop.set()
    if th:
        th.join()
    u.close()
    gaps = [(b - a) / 1e6 for a, b in zip(shm_t, shm_t[1:])]
    return {"shm_records": len(shm_t), "shm_lost": lost_shm, "gap_p50_ms": round(pct(gaps, 50), 3),
            "gap_p99_ms": round(pct(gaps, 99), 3), "udp_records": udp_n,
            "flood_datagrams": sent[0] if sent else 0}


def main():
    with daemon(synthetic_config(RATE)) as d:
        quiet = measure(d, False)
        loud = measure(d, True)
        with fovea.Client(str(d.runtime)) as c:
            st = c.control({"cmd": "status"})["udp"]
    emit("UDP flood on loopback", {"rate_hz": RATE, "seconds": SECONDS, "flood_pps": FLOOD_PPS,
                                   "without_flood": quiet, "with_flood": loud,
                                   "daemon_bad_datagrams": st.get("bad_datagrams"),
                                   "subscribers_after": st.get("subscribers")})


if __name__ == "__main__":
    main()

"""Daemon kill -9 and restart with clients attached: the time from the new
daemon's start until every client reads again, and the samples lost (the
device's samples not published while no daemon ran, from the t_host gap)."""

import threading
import time

import fovea
from faultlib import daemon, emit, summary_ms, synthetic_config

CLIENTS, RATE, TRIALS, DOWN_S = 4, 500, 5, 0.5


def main():
    resumes, gaps = [], []
    with daemon(synthetic_config(RATE)) as d:
        clients = [fovea.Client(str(d.runtime)) for _ in range(CLIENTS)]
        readers = [c.reader("gaze") for c in clients]
        for _ in range(TRIALS):
            for r in readers:
                r.wait(1.0)
                r.read_new()
            last_t = max(int(r.latest()["h"]["t_host_ns"]) for r in readers)
            gen = clients[0].generation
            d.kill()
            time.sleep(DOWN_S)
            t0 = time.monotonic()
            d.start()
            firsts = [None] * CLIENTS

            def follow(i):
                while time.monotonic() - t0 < 10:
                    try:
                        readers[i].wait(0.05)
                        recs, _ = readers[i].read_new()
                    except fovea.FoveaError:
                        continue
                    if len(recs) and clients[i].generation != gen:
                        firsts[i] = (time.monotonic(), int(recs[0]["h"]["t_host_ns"]))
                        return
            ts = [threading.Thread(target=follow, args=(i,)) for i in range(CLIENTS)]
            for t in ts:
                t.start()
            for t in ts:
                t.join()
            if None in firsts:
                raise RuntimeError("a client never read again")
            resumes.append(max(f[0] for f in firsts) - t0)
            gaps.append((min(f[1] for f in firsts) - last_t) / 1e9)
    emit("kill -9 + restart", {"clients": CLIENTS, "rate_hz": RATE, "trials": TRIALS, "down_s": DOWN_S,
                               "restart_to_every_client_reading": summary_ms(resumes),
                               "samples_not_published": [round(g * RATE) for g in gaps],
                               "note": "samples lost = the device's samples while no daemon ran (down time + "
                                       "start-up); none of the published ones is lost"})


if __name__ == "__main__":
    main()

"""SIGSTOP the daemon under waiting clients: the time until each client is
told the daemon is stale (DaemonStaleError / FOVEA_ERR_STALE), and after
SIGCONT the time until records flow again."""

import signal
import threading
import time

import fovea
from faultlib import daemon, emit, summary_ms, synthetic_config

CLIENTS, TRIALS = 4, 3


def main():
    told, resumed = [], []
    with daemon(synthetic_config(500)) as d:
        readers = [fovea.Client(str(d.runtime)).reader("gaze") for _ in range(CLIENTS)]
        for _ in range(TRIALS):
            for r in readers:
                r.wait(1.0)
                r.read_new()
            t_stop = [None] * CLIENTS

            def wait_stale(i):
                r = readers[i]
                while True:
                    try:
                        if r.wait(30.0):
                            r.read_new()
                    except fovea.DaemonStaleError:
                        t_stop[i] = time.monotonic()
                        return
            ts = [threading.Thread(target=wait_stale, args=(i,)) for i in range(CLIENTS)]
            for t in ts:
                t.start()
            time.sleep(0.3)
            t0 = time.monotonic()
            d.proc.send_signal(signal.SIGSTOP)
            for t in ts:
                t.join(60)
            told += [t - t0 for t in t_stop]
            for r in readers:
                r.read_new()  # what was published before the stop
            d.proc.send_signal(signal.SIGCONT)
            t1 = time.monotonic()
            for r in readers:
                while True:
                    try:
                        if r.wait(5.0):
                            break
                    except fovea.DaemonStaleError:
                        pass
            resumed.append(time.monotonic() - t1)
    emit("SIGSTOP", {"clients": CLIENTS, "trials": TRIALS, "stale_bound_ms": 1000,
                     "stop_to_client_told_stale": summary_ms(told), "cont_to_records_again": summary_ms(resumed)})


if __name__ == "__main__":
    main()

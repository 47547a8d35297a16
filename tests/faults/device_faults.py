"""Device faults on each transport, played by the fovea-sim emulators against
a real fovead: a stall, an unplug (disconnect + reconnect) and garbage, on
the ISCAN (serial, a real pty) and the SMI iView X (UDP). Times are taken
from the records themselves: detect = the device status turning LOST minus
the last gaze sample before the fault; resume = the first gaze sample after
the fault ended minus the fault's end (last sample + the fault's length)."""

import os
import pathlib
import signal
import socket
import subprocess
import tempfile
import time

import fovea
from faultlib import SIM, Daemon, emit

STALL_MS, DOWN_MS, AT_S, RUN_S = 1500, 1000, 2.0, 6.0
LOST = 3  # FOVEA_DEV_LOST


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def setups(tmp):
    link = str(tmp / "iscan.tty")
    cmd_port, data_port = free_port(), free_port()
    return {
        "serial (iscan)": (
            [str(SIM), "iscan", "--link", link, "--rate", "120", "--words", "por_h,por_v"],
            f'[[device]]\nname = "iscan"\ndriver = "iscan"\npath = "{link}"\nwords = ["por_h", "por_v"]\n',
            link),
        "udp (smi)": (
            [str(SIM), "smi", "--host", "127.0.0.1", "--command-port", str(cmd_port), "--data-port", str(data_port),
             "--rate", "250"],
            f'[[device]]\nname = "smi"\ndriver = "smi"\nhost = "127.0.0.1"\ncommand_port = {cmd_port}\n'
            f'data_port = {data_port}\nlocal_host = "127.0.0.1"\n', None),
    }


def run_one(tmp, sim_cmd, dev_cfg, link, fault_args, fault_ms):
    sim = subprocess.Popen(sim_cmd + fault_args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        if link:
            for _ in range(200):
                if os.path.exists(link):
                    break
                time.sleep(0.01)
        d = Daemon("[udp]\nenabled = false\n\n" + dev_cfg, tmp)
        d.start()
        try:
            c = fovea.Client(str(d.runtime))
            g, st = c.reader("gaze"), c.reader("status")
            gaze, states = [], []
            t_end = time.monotonic() + RUN_S
            while time.monotonic() < t_end:
                g.wait(0.05)
                recs, _ = g.read_new()
                gaze += [int(x) for x in recs["h"]["t_host_ns"]]
                srecs, _ = st.read_new()
                states += [(int(s["h"]["t_host_ns"]), int(s["state"])) for s in srecs]
        finally:
            d.stop()
    finally:
        sim.send_signal(signal.SIGTERM)
        sim.wait(5)
    if len(gaze) < 10:
        return {"error": f"only {len(gaze)} gaze samples"}
    gaps = [(b - a, a, b) for a, b in zip(gaze, gaze[1:])]
    gap, before, after = max(gaps)
    out = {"samples": len(gaze), "longest_gap_ms": round(gap / 1e6, 1)}
    lost = [t for t, s in states if s == LOST and t >= before]
    if fault_ms:
        out["detect_ms"] = round((lost[0] - before) / 1e6, 1) if lost else None
        out["resume_ms"] = round((after - before) / 1e6 - fault_ms, 1)
    else:
        out["went_lost"] = bool([s for _, s in states if s == LOST])
    return out


def main():
    if not SIM.exists():
        emit("device faults", {"skipped": f"{SIM} not built (cmake --build build --target fovea-sim)"})
        return
    faults = {"stall": (["--stall-at", str(AT_S), "--stall-ms", str(STALL_MS)], STALL_MS),
              "unplug": (["--disconnect-at", str(AT_S), "--reconnect-ms", str(DOWN_MS)], DOWN_MS),
              "garbage": (["--garbage-every", "0.5"], 0)}
    results = {}
    for name, (sim_cmd, dev_cfg, link) in setups(pathlib.Path(tempfile.mkdtemp())).items():
        for fault, (args, ms) in faults.items():
            with tempfile.TemporaryDirectory(prefix="fovea-dev-") as t:
                results[f"{name} {fault}"] = run_one(pathlib.Path(t), sim_cmd, dev_cfg, link, args, ms)
    emit("device faults", {"stall_ms": STALL_MS, "unplug_ms": DOWN_MS, "results": results})


if __name__ == "__main__":
    main()

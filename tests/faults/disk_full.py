"""Disk full while the daemon writes a device log: an ISCAN emulator on a
real pty, its adaptor recording to a 64 KiB tmpfs (needs root). The daemon
keeps streaming (records counted after the disk filled) and the log's last
line says why it stopped."""

import os
import pathlib
import signal
import subprocess
import tempfile
import time

import fovea
from faultlib import SIM, Daemon, emit

RATE = 240


def main():
    if os.geteuid() != 0:
        emit("disk full while logging", {"skipped": "needs root to mount a small tmpfs"})
        return
    if not SIM.exists():
        emit("disk full while logging", {"skipped": f"{SIM} not built"})
        return
    work = pathlib.Path(tempfile.mkdtemp(prefix="fovea-full-"))
    mnt = work / "mnt"
    mnt.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)], check=True)
    log, link = mnt / "iscan.log", str(work / "iscan.tty")
    sim = subprocess.Popen([str(SIM), "iscan", "--link", link, "--rate", str(RATE), "--words", "por_h,por_v",
                            "--truth", str(work / "truth.jsonl")],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(200):
            if os.path.exists(link):
                break
            time.sleep(0.01)
        d = Daemon(f'[udp]\nenabled = false\n\n[[device]]\nname = "iscan"\ndriver = "iscan"\npath = "{link}"\n'
                   f'words = ["por_h", "por_v"]\nrate_hz = {RATE}\nlog = "{log}"\n', work)
        d.start()
        try:
            r = fovea.Client(str(d.runtime)).reader("gaze")
            t0 = time.monotonic()
            while time.monotonic() - t0 < 30 and "# Stopped" not in log.read_text():
                time.sleep(0.05)
            t_full = time.monotonic() - t0
            r.read_new()
            time.sleep(1.0)
            recs, _ = r.read_new(max_records=100000)
            alive = d.proc.poll() is None
            last = log.read_text().rstrip("\n").split("\n")[-1]
            said = [line for line in d.log.read_text().splitlines() if "device log" in line][:1]
        finally:
            d.stop()
    finally:
        sim.send_signal(signal.SIGTERM)
        sim.wait(5)
        subprocess.run(["umount", str(mnt)])
    emit("disk full while logging", {"tmpfs_kib": 64, "rate_hz": RATE, "full_after_s": round(t_full, 2),
                                     "records_in_the_second_after": len(recs), "daemon_alive": alive,
                                     "log_last_line": last, "daemon_log_says": said})


if __name__ == "__main__":
    main()

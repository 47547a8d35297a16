"""Runs every fault script (one JSON line each): python3 tests/faults/run_all.py
Exits 1 naming the scripts that failed, so a failure is never only a line of output."""

import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
SCRIPTS = ("kill9.py", "sigstop.py", "slow_reader.py", "udp_flood.py", "disk_full.py", "device_faults.py")

failed = []
for script in SCRIPTS:
    r = subprocess.run([sys.executable, str(HERE / script)], capture_output=True, text=True)
    sys.stdout.write(r.stdout)
    if r.returncode:
        failed.append(script)
        print('{"fault": "%s", "error": %r, "exit": %d}' % (script, r.stderr[-500:], r.returncode))
if failed:
    print(f"run_all: {len(failed)} of {len(SCRIPTS)} fault scripts failed: {', '.join(failed)}", file=sys.stderr)
    sys.exit(1)

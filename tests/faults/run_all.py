"""Runs every fault script (one JSON line each): python3 tests/faults/run_all.py"""

import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
for script in ("kill9.py", "sigstop.py", "slow_reader.py", "udp_flood.py", "disk_full.py", "device_faults.py"):
    r = subprocess.run([sys.executable, str(HERE / script)], capture_output=True, text=True)
    sys.stdout.write(r.stdout)
    if r.returncode:
        print('{"fault": "%s", "error": %r}' % (script, r.stderr[-500:]))

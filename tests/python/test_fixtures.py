"""The test fixtures themselves: a fovead started by conftest's Daemon dies
with the process that started it (a pytest killed mid-run must not leave a
daemon on sockets and ptys that later tests reuse)."""

import os
import pathlib
import subprocess
import sys
import time

from conftest import FOVEAD, wait_until

HERE = pathlib.Path(__file__).resolve().parent
STARTER = """
import os, pathlib, sys
sys.path.insert(0, sys.argv[1])
from conftest import Daemon, scripted_config
tmp = pathlib.Path(sys.argv[2])
(tmp / "run").mkdir()
d = Daemon(tmp / "run", scripted_config(), tmp / "fovead.log").start()
print(d.proc.pid, flush=True)
os._exit(0)  # as if killed: no fixture teardown stops the daemon
"""


def gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] == "Z"  # a zombie no one reaped yet is gone too
    except FileNotFoundError:
        return True


def test_a_daemon_dies_with_the_process_that_started_it(tmp_path):
    assert FOVEAD.exists(), "build first"
    out = subprocess.run([sys.executable, "-c", STARTER, str(HERE), str(tmp_path)], capture_output=True, text=True,
                         timeout=30, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    pid = int(out.stdout.split()[0])
    assert wait_until(lambda: gone(pid), timeout=10), f"fovead {pid} outlived its starter"

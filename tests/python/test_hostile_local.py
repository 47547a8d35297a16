"""fovead against other local users (issue 11): a squatted segment name, a
runtime folder left open, a lock file that is a symlink. Real fovead
processes, real /dev/shm; the other user is uid 65534 (needs root)."""

import os
import shutil
import stat
import subprocess
import tempfile
import time

import pytest

import fovea
from conftest import FOVEAD, Daemon, scripted_config
from fovea.names import SHM_DIR, shm_name

needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="needs root to act as another user (uid 65534)")


@needs_root
def test_squatted_segment_name_does_not_stop_the_daemon():
    """uid 65534 holds the canonical name; the daemon runs as uid 1000 (root
    could simply remove the squatter's file)."""
    base = tempfile.mkdtemp(prefix="fovea-squat-")
    os.chmod(base, 0o755)
    run = os.path.join(base, "run")
    os.mkdir(run, 0o750)
    os.chown(run, 1000, 1000)
    cfg = os.path.join(base, "fovead.toml")
    with open(cfg, "w") as f:
        f.write(scripted_config())
    os.chmod(cfg, 0o644)
    squat = SHM_DIR + shm_name(run)
    fd = os.open(squat, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o644)
    os.ftruncate(fd, 4096)
    os.fchown(fd, 65534, 65534)  # another user got there first
    os.close(fd)
    log = open(os.path.join(base, "fovead.log"), "wb")
    proc = subprocess.Popen(["setpriv", "--reuid=1000", "--regid=1000", "--clear-groups", str(FOVEAD),
                             "--config", cfg, "--runtime-dir", run], stdout=log, stderr=subprocess.STDOUT)
    try:
        c = None
        for _ in range(250):
            try:
                c = fovea.Client(run)
                break
            except fovea.FoveaError:
                assert proc.poll() is None, open(log.name).read()
                time.sleep(0.02)
        assert c is not None, open(log.name).read()
        assert c.shm_name.startswith(shm_name(run) + ".")  # found through RUNTIME/segment
        assert c.control({"cmd": "ping"})["ok"]
        assert c.reader("gaze").wait(2.0)
        c.close()
        assert "is held by uid 65534" in open(log.name).read()
    finally:
        proc.terminate()
        proc.wait(10)
        log.close()
        os.unlink(squat)
        shutil.rmtree(base, ignore_errors=True)


@needs_root
def test_a_squatted_name_is_not_read_as_the_daemon(tmp_path, runtime_dir):
    """Without a daemon, a crafted segment under the canonical name (another
    user's) is refused by the client instead of being read as gaze."""
    squat = SHM_DIR + shm_name(str(runtime_dir))
    from fake_segment import FakeSegment
    s = FakeSegment(runtime_dir)
    s.publish()
    os.chown(squat, 65534, 65534)
    try:
        with pytest.raises(fovea.ProtocolError, match="belongs to uid 65534"):
            fovea.Client(str(runtime_dir))
    finally:
        s.close()


def test_an_open_runtime_folder_is_closed(tmp_path, runtime_dir, fovead):
    os.chmod(runtime_dir, 0o777)
    fovead()
    assert stat.S_IMODE(os.stat(runtime_dir).st_mode) == 0o750


@needs_root
def test_a_runtime_folder_of_another_user_is_refused(tmp_path, runtime_dir):
    os.chown(runtime_dir, 65534, 65534)
    d = Daemon(runtime_dir, scripted_config(), tmp_path / "fovead.log")
    with pytest.raises(AssertionError, match="belongs to uid 65534"):
        d.start()


def test_lock_file_symlink_is_not_followed(tmp_path, runtime_dir, fovead):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    os.symlink(victim, runtime_dir / "fovead.lock")
    fovead()
    assert victim.read_text() == "precious\n"  # not truncated, not overwritten
    assert not os.path.islink(runtime_dir / "fovead.lock")

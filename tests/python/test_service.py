"""fovead as a system service, without systemd as PID 1 (this machine has
none): the units are installed into a DESTDIR, and the test plays the
service manager's part the unit file describes - it creates the runtime
folder with the unit's mode, binds the control socket like fovead.socket
(socket activation: a client connects before the daemon runs), starts the
installed daemon as a throwaway unprivileged service user with the unit's
UMask, and receives READY=1 and WATCHDOG=1 on a notify socket. Throwaway
users (reader, operator, outsider) then check the permissions. Needs root
for useradd/setpriv; skips otherwise."""

import configparser
import grp
import os
import pathlib
import pwd
import re
import shutil
import socket
import tempfile
import stat
import subprocess
import time
import uuid

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
FOVEAD = BUILD / "bin" / "fovead"

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="needs root: creates throwaway users with useradd")


def unit_settings(path: pathlib.Path) -> dict:
    """The [Service] keys of a unit file (last value wins, as in systemd)."""
    p = configparser.ConfigParser(strict=False, interpolation=None, delimiters=("=",))
    p.optionxform = str
    p.read(path)
    return dict(p["Service"])


def install(dest: pathlib.Path, *components):
    for c in components:
        subprocess.run(["cmake", "--install", str(BUILD), "--prefix", "/usr", "--component", c], check=True,
                       env={**os.environ, "DESTDIR": str(dest)}, capture_output=True)


class Users:
    """Throwaway users and groups, removed at the end."""

    def __init__(self):
        self.tag = uuid.uuid4().hex[:6]
        self.users, self.groups = [], []

    def group(self, role):
        name = f"fvt{role}{self.tag}"
        subprocess.run(["groupadd", "--system", name], check=True)
        self.groups.append(name)
        return name

    def user(self, role, groups=()):
        name = f"fvt{role}{self.tag}"
        cmd = ["useradd", "--system", "--no-create-home", "--shell", "/usr/sbin/nologin", "--user-group"]
        if groups:
            cmd += ["--groups", ",".join(groups)]
        subprocess.run(cmd + [name], check=True)
        self.users.append(name)
        return name

    def remove(self):
        for u in self.users:
            subprocess.run(["userdel", u], capture_output=True)
        for g in self.groups:
            subprocess.run(["groupdel", g], capture_output=True)


def as_user(user, argv, env=None, **kw):
    """Runs argv as user with that user's groups and no capabilities."""
    return subprocess.run(["setpriv", "--reuid", user, "--regid", user, "--init-groups", "--inh-caps=-all", "--"]
                          + argv, env=env, capture_output=True, text=True, timeout=30, **kw)


@pytest.fixture(scope="module")
def service(tmp_path_factory):
    if not FOVEAD.exists():
        pytest.skip(f"{FOVEAD} not built")
    # Not under pytest's basetemp (0700): the throwaway users walk this tree.
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="fovea-service-"))
    os.chmod(tmp, 0o755)
    dest = tmp / "dest"
    install(dest, "daemon", "lib")
    users = Users()
    try:
        svc = users.user("svc")  # the service user and its group, like sysusers' fovea
        oper_group = users.group("op")
        reader = users.user("rd", groups=[svc])
        operator = users.user("opr", groups=[svc, oper_group])
        outsider = users.user("out")
        unit = unit_settings(dest / "usr/lib/systemd/system/fovead.service")
        # The runtime folder as the unit makes it: RuntimeDirectoryMode, owned by User/Group.
        run = tmp / "run"
        run.mkdir()
        os.chmod(run, int(unit["RuntimeDirectoryMode"], 8))
        shutil.chown(run, svc, svc)
        # fovead.socket: bound before the daemon exists, SocketMode/User/Group as in the .socket unit.
        sock_unit = configparser.ConfigParser(strict=False, interpolation=None, delimiters=("=",))
        sock_unit.optionxform = str
        sock_unit.read(dest / "usr/lib/systemd/system/fovead.socket")
        listen = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        listen.bind(str(run / "control"))
        os.chmod(run / "control", int(sock_unit["Socket"]["SocketMode"], 8))
        shutil.chown(run / "control", svc, svc)
        listen.listen(16)
        # A client that starts before the daemon: its connection waits in the backlog.
        early = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        early.connect(str(run / "control"))
        early.sendall(b'{"cmd":"ping"}\n')
        notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        notify.bind(str(tmp / "notify"))
        os.chmod(tmp / "notify", 0o777)
        notify.settimeout(20)
        config = tmp / "fovead.toml"
        # The shipped default, on any free UDP port: 4747 may be taken on a shared machine.
        shipped = (dest / "etc/fovea/fovead.toml").read_text()
        assert "\nport = 4747" in shipped
        # The shipped [access] names the packaged groups; the test's own stand in for them.
        shipped = shipped.replace('reader_groups = ["fovea"]', f'reader_groups = ["{svc}"]')
        shipped = shipped.replace('operator_groups = ["fovea-operator"]', f'operator_groups = ["{oper_group}"]')
        config.write_text(shipped.replace("\nport = 4747", "\nport = 0"))
        os.chmod(config, 0o644)
        # ExecStart= with the install tree's paths and the test's folders.
        argv = unit["ExecStart"].split()
        assert argv[0] == "/usr/bin/fovead" and "--runtime-dir" in argv and "--config" in argv
        argv[0] = str(dest / "usr/bin/fovead")
        argv[argv.index("--config") + 1] = str(config)
        argv[argv.index("--runtime-dir") + 1] = str(run)
        umask = int(unit["UMask"], 8)
        env = {"PATH": "/usr/bin:/bin", "NOTIFY_SOCKET": str(tmp / "notify"), "WATCHDOG_USEC": "400000",
               "LISTEN_FDS": "1", "LD_LIBRARY_PATH": str(dest / "usr/lib")}
        log = open(tmp / "fovead.log", "wb")
        # LISTEN_PID must be the daemon's own pid: set it in the shell that then execs it.
        fd = listen.fileno()
        move = "" if fd == 3 else f"exec 3<&{fd} {fd}<&-; "
        shell = move + f"umask {umask:04o}; export LISTEN_PID=$$; exec " + " ".join(
            ["setpriv", "--reuid", svc, "--regid", svc, "--init-groups", "--inh-caps=-all", "--"] + argv)
        proc = subprocess.Popen(["bash", "-c", shell], env=env, stdout=log, stderr=subprocess.STDOUT,
                                pass_fds=[fd])
        listen.close()
        messages = []
        try:
            while not any(m.startswith("READY=1") for m in messages):
                messages.append(notify.recv(4096).decode())
        except TimeoutError:
            proc.kill()
            raise AssertionError(f"no READY=1 (exit {proc.wait()}): {(tmp / 'fovead.log').read_text()}")
        yield {"dest": dest, "run": run, "proc": proc, "svc": svc, "op_group": oper_group, "reader": reader,
               "operator": operator,
               "outsider": outsider, "notify": notify, "early": early, "unit": unit, "tmp": tmp,
               "env": {"PATH": "/usr/bin:/bin", "LD_LIBRARY_PATH": str(dest / "usr/lib")}}
        proc.terminate()
        proc.wait(10)
        log.close()
    finally:
        users.remove()
        shutil.rmtree(tmp, ignore_errors=True)


def fovea_cli(s, user, *args):
    return as_user(user, [str(s["dest"] / "usr/bin/fovea"), *args, "--runtime-dir", str(s["run"])], env=s["env"])


def test_early_client_is_answered_through_socket_activation(service):
    service["early"].settimeout(10)
    assert service["early"].recv(4096).startswith(b'{"ok":true')


def test_daemon_runs_as_the_service_user_with_the_units_umask(service):
    status = pathlib.Path(f"/proc/{service['proc'].pid}/status").read_text()
    uid = pwd.getpwnam(service["svc"]).pw_uid
    assert re.search(rf"^Uid:\s+{uid}\s+{uid}\s+{uid}\s+{uid}$", status, re.M), status
    assert re.search(r"^CapEff:\s+0+$", status, re.M)
    gid = grp.getgrnam(service["svc"]).gr_gid
    lock = os.stat(service["run"] / "fovead.lock")
    umask = int(service["unit"]["UMask"], 8)
    assert (lock.st_uid, lock.st_gid) == (uid, gid)
    assert stat.S_IMODE(lock.st_mode) & umask == 0
    segs = [p for p in pathlib.Path("/dev/shm").glob("fovea.*") if p.stat().st_uid == uid]
    assert len(segs) == 1
    st = segs[0].stat()
    assert st.st_gid == gid and stat.S_IMODE(st.st_mode) == 0o640


def test_watchdog_pings_from_the_main_loop(service):
    # WATCHDOG_USEC=400000: a ping at least every 200 ms; wait for three.
    pings = 0
    deadline = time.monotonic() + 30
    while pings < 3 and time.monotonic() < deadline:
        if service["notify"].recv(4096).decode() == "WATCHDOG=1":
            pings += 1
    assert pings == 3


def test_reader_group_member_reads(service):
    r = fovea_cli(service, service["reader"], "status")
    assert r.returncode == 0, r.stderr
    assert "streams:" in r.stdout
    r = fovea_cli(service, service["reader"], "tail", "gaze", "--count", "3", "--json")
    assert r.returncode == 0, r.stderr
    assert len([l for l in r.stdout.splitlines() if l.startswith("{")]) == 3


def test_user_outside_the_group_is_refused_by_permissions(service):
    r = fovea_cli(service, service["outsider"], "status")
    assert r.returncode != 0
    assert "ermission denied" in r.stderr, r.stderr
    # Not even the segment: the runtime folder and the segment are closed to others.
    segs = [p for p in pathlib.Path("/dev/shm").glob("fovea.*")
            if p.stat().st_uid == pwd.getpwnam(service["svc"]).pw_uid]
    r = as_user(service["outsider"], ["cat", str(segs[0])])
    assert r.returncode != 0 and "ermission denied" in r.stderr


def hup_and_wait(s):
    """SIGHUP, then wait for the daemon to log the reload (no sleeping on luck)."""
    log = s["tmp"] / "fovead.log"
    before = log.read_text().count("configuration reloaded")
    subprocess.run(["kill", "-HUP", str(s["proc"].pid)], check=True)
    deadline = time.monotonic() + 30
    while log.read_text().count("configuration reloaded") == before:
        assert time.monotonic() < deadline, f"no reload logged: {log.read_text()}"
        time.sleep(0.05)


def access_table(s) -> str:
    return f'\n[access]\nreader_groups = ["{s["svc"]}"]\noperator_groups = ["{s["op_group"]}"]\n'


def test_only_operators_calibrate_or_reload(service):
    cfg = service["tmp"] / "fovead.toml"
    text = re.sub(r"^\[access\]\n(?:[a-z_]+ = .*\n)*", "", cfg.read_text(), flags=re.M)  # the shipped groups
    cfg.write_text(text + access_table(service))
    try:
        hup_and_wait(service)
        for user, allowed in ((service["reader"], False), (service["operator"], True)):
            for req in ('{"cmd":"status"}', '{"cmd":"reload"}', '{"cmd":"calibrate","action":"clear"}'):
                r = as_user(user, ["python3", "-c", f"""
import socket,sys
s=socket.socket(socket.AF_UNIX); s.connect({str(service['run'] / 'control')!r})
s.sendall({req!r}.encode()+b"\\n"); sys.stdout.write(s.makefile().readline())"""], env=service["env"])
                assert r.returncode == 0, r.stderr
                if allowed or req == '{"cmd":"status"}':  # readers keep status
                    assert r.stdout.startswith('{"ok":true'), (user, req, r.stdout)
                else:
                    assert r.stdout.startswith('{"ok":false') and "needs the operator role" in r.stdout, \
                        (user, req, r.stdout)
    finally:
        cfg.write_text(text)
        hup_and_wait(service)

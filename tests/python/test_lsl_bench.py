"""bench/lsl_latency.py runs end to end over loopback and accounts for every
sample it sent (its timings are a benchmark, not checked here)."""

import configparser
import importlib.util
import json
import pathlib
import subprocess
import sys

import pytest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "bench" / "lsl_latency.py"


def load_bench():
    spec = importlib.util.spec_from_file_location("lsl_latency", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_loopback_only_config(tmp_path):
    cfg = configparser.ConfigParser()
    cfg.optionxform = str
    cfg.read(load_bench().write_loopback_config(str(tmp_path), "s1"))
    assert cfg["ports"]["IPv6"] == "disable"
    assert cfg["multicast"]["ResolveScope"] == "machine"
    for key in ("MachineAddresses", "AddressesOverride"):
        assert cfg["multicast"][key] == "{127.0.0.1}"
    assert cfg["multicast"]["ListenAddress"] == "127.0.0.1"
    assert cfg["lab"]["KnownPeers"] == "{127.0.0.1}" and cfg["lab"]["SessionID"] == "s1"


def test_short_run_accounts_for_every_sample():
    pytest.importorskip("pylsl", reason="pylsl not installed (scripts/bootstrap.sh installs it)")
    p = subprocess.run([sys.executable, str(SCRIPT), "--seconds", "0.5", "--rate", "200", "--warmup", "0.2"],
                       capture_output=True, text=True, timeout=60)
    lines = p.stdout.strip().splitlines()
    assert p.returncode == 0 and len(lines) == 1, (p.stdout, p.stderr)
    out = json.loads(lines[0])
    assert out["impl"].startswith("pylsl ")
    assert out["n"] + out["missing"] == 100 and out["n"] > 0, out
    assert out["p50_us"] <= out["p90_us"] <= out["p99_us"]
    assert out["p50_us"] > 0

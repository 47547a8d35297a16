"""The seat's Modbus side against independent stacks: pymodbus as a
third-party drive that our seat_modbus driver drives (pymodbus server, our
client), pymodbus as a client of our emulator (TCP and RTU over a pty), and
mbpoll (Debian's command-line master) against the emulator. Truth is the
peer's own view (pymodbus) or the emulator's ground truth."""

import json
import re
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import pytest
from conftest import die_with_parent

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
SIM = BUILD / "bin" / "fovea-sim"
DRIVE_PY = pathlib.Path(__file__).with_name("seat_pymodbus_drive.py")

pymodbus_client = pytest.importorskip("pymodbus.client", reason="pymodbus not installed (scripts/bootstrap.sh)")


def need_sim():
    if not SIM.exists():
        pytest.skip(f"{SIM} not built")


def s16(v):
    return v - 65536 if v >= 32768 else v


class Emulator:
    """fovea-sim seat in a subprocess; first stdout line = where it serves."""

    def __init__(self, tmp_path, transport, *args):
        need_sim()
        self.truth = tmp_path / "truth.jsonl"
        cmd = [str(SIM), "seat", "--transport", transport, "--truth", str(self.truth), *args]
        if transport == "modbus-rtu":
            cmd += ["--link", str(tmp_path / "seat.tty")]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     preexec_fn=die_with_parent)
        self.where = self.proc.stdout.readline().strip()
        assert self.where, self.proc.stderr.read()

    @property
    def port(self):
        return int(self.where.rsplit(":", 1)[1])

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=5)
        return [json.loads(l) for l in self.truth.read_text().splitlines() if l]


def poll(f, timeout=4.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = f()
        if v:
            return v
        time.sleep(0.02)
    return None


def test_our_driver_drives_a_pymodbus_drive(tmp_path):
    need_sim()
    port_file, report = tmp_path / "port", tmp_path / "report.json"
    drive = subprocess.Popen([sys.executable, str(DRIVE_PY), str(port_file), str(report)], stderr=subprocess.DEVNULL,
                             preexec_fn=die_with_parent)
    try:
        assert poll(port_file.exists), "the pymodbus drive did not start"
        port = int(poll(port_file.read_text))
        out = subprocess.run(
            [str(SIM), "drive", "--adaptor", f'{{driver="seat_modbus", transport="tcp", port={port}, rate_hz=50}}',
             "--at", "0.1:move 12 -6", "--seconds", "1.2"],
            capture_output=True, text=True, timeout=20, check=True)
        time.sleep(0.3)  # the drive's plant takes the close-time writes
    finally:
        drive.send_signal(signal.SIGTERM)
        drive.wait(timeout=5)
    states = [json.loads(l) for l in out.stdout.splitlines()]
    assert len(states) > 30
    last = states[-1]
    # What the pymodbus drive reported back is what our driver published.
    assert last["pitch_deg"] == pytest.approx(12.0, abs=0.011)
    assert last["roll_deg"] == pytest.approx(-6.0, abs=0.011)
    assert last["flags"] & 0x1 and last["flags"] & 0x2  # enabled, homed
    assert last["command_seq"] == 1
    seen = json.loads(report.read_text())
    assert seen["comm_timeout_ms"] == 250  # the device's own watchdog was armed
    assert seen["heartbeat_max"] > 30      # counted up every tick
    assert seen["enabled_ever"] and not seen["enabled_now"]  # enabled, then disabled on close
    assert seen["targets"] == [0, 0]       # neutral on close


def test_pymodbus_tcp_client_drives_our_emulator(tmp_path):
    emu = Emulator(tmp_path, "modbus-tcp")
    c = pymodbus_client.ModbusTcpClient("127.0.0.1", port=emu.port)
    try:
        assert c.connect()
        assert not c.write_coil(0, True, slave=1).isError()
        assert not c.write_registers(0, [1500, (-800) & 0xFFFF], slave=1).isError()

        def settled():
            r = c.read_input_registers(0, 4, slave=1)
            assert not r.isError()
            p, q = s16(r.registers[0]), s16(r.registers[1])
            return r.registers if abs(p - 1500) <= 10 and abs(q + 800) <= 10 else None

        regs = poll(settled)
        assert regs, "the emulated seat did not reach the target pymodbus wrote"
        assert regs[2] & 0x3 == 0x3  # status: enabled, homed
        assert regs[3] == 0          # no alarm
        bad = c.read_input_registers(400, 2, slave=1)  # outside the map: an exception, not a hang
        assert bad.isError()
    finally:
        c.close()
    truth = emu.stop()
    assert truth[-1]["target_pitch_deg"] == pytest.approx(15.0)
    assert truth[-1]["target_roll_deg"] == pytest.approx(-8.0)
    # The registers carry the model's attitude, 0.01 deg per count.
    assert s16(regs[0]) / 100 == pytest.approx(truth[-1]["pitch_deg"], abs=0.15)


def test_pymodbus_rtu_client_drives_our_emulator_over_a_pty(tmp_path):
    pytest.importorskip("serial", reason="pyserial not installed (scripts/bootstrap.sh)")
    emu = Emulator(tmp_path, "modbus-rtu", "--slave", "7")
    c = pymodbus_client.ModbusSerialClient(port=emu.where, baudrate=115200, parity="N", timeout=0.5)
    try:
        assert c.connect()
        assert not c.write_coil(0, True, slave=7).isError()
        assert not c.write_register(1, 2000, slave=7).isError()

        def settled():
            r = c.read_input_registers(0, 2, slave=7)
            return (not r.isError()) and abs(s16(r.registers[1]) - 2000) <= 10

        assert poll(settled)
        assert c.read_input_registers(0, 2, slave=3).isError()  # another slave's address: no answer
    finally:
        c.close()
    assert emu.stop()[-1]["target_roll_deg"] == pytest.approx(20.0)


@pytest.mark.skipif(shutil.which("mbpoll") is None, reason="mbpoll not installed (Debian package mbpoll)")
@pytest.mark.parametrize("transport", ["modbus-tcp", "modbus-rtu"])
def test_mbpoll_writes_and_reads_our_emulator(tmp_path, transport):
    emu = Emulator(tmp_path, transport)
    link = (["-m", "tcp", "-p", str(emu.port), "127.0.0.1"] if transport == "modbus-tcp"
            else ["-m", "rtu", "-b", "115200", "-P", "none", emu.where])
    # mbpoll's references are 1-based: -r 1 is protocol address 0; write
    # values follow the host or device.
    def mb(*args, values=()):
        r = subprocess.run(["mbpoll", "-a", "1", "-1", *link[:-1], *args, link[-1], *values],
                           capture_output=True, text=True, timeout=10)
        assert r.returncode == 0, r.stdout + r.stderr
        return {int(k): int(v) for k, v in re.findall(r"^\[(\d+)\]:\s+(-?\d+)", r.stdout, re.M)}

    mb("-t", "0", "-r", "1", values=["1"])                  # enable coil
    mb("-t", "4", "-r", "1", values=["1000", "700"])         # pitch 10 deg, roll 7 deg
    assert mb("-t", "4", "-r", "1", "-c", "2") == {1: 1000, 2: 700}
    regs = poll(lambda: (lambda r: r if abs(r[1] - 1000) <= 10 and abs(r[2] - 700) <= 10 else None)(
        mb("-t", "3", "-r", "1", "-c", "4")))
    assert regs, "the seat did not get there"
    assert regs[3] & 0x3 == 0x3 and regs[4] == 0
    truth = emu.stop()
    assert truth[-1]["target_pitch_deg"] == pytest.approx(10.0)
    assert truth[-1]["requests"] >= 2

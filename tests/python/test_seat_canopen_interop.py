"""The seat's CANopen side against the canopen package (an independent
CiA 301 stack), over the Unix test bus (can_unix_bus.py; this kernel has no
SocketCAN): canopen as the master of our CiA 402 emulator (SDO both ways and
aborts, NMT, heartbeat, SYNC + PDOs, the 402 state machine), and canopen's
LocalNode as the SDO server our seat_canopen driver sets up (it checks the
sizes of our expedited transfers against the object types)."""

import json
import os
import pathlib
import signal
import socket
import struct
import subprocess
import time

import pytest

canopen = pytest.importorskip("canopen", reason="canopen not installed (scripts/bootstrap.sh)")
can = pytest.importorskip("can", reason="python-can not installed (scripts/bootstrap.sh)")
from can_unix_bus import UnixCanBus  # noqa: E402
from conftest import die_with_parent

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FOVEA_BUILD_DIR", ROOT / "build"))
SIM = BUILD / "bin" / "fovea-sim"


def need_sim():
    if not SIM.exists():
        pytest.skip(f"{SIM} not built")


def u(b):
    return int.from_bytes(b, "little")


@pytest.fixture
def emulator(tmp_path):
    need_sim()
    sock = tmp_path / "can.sock"
    truth = tmp_path / "truth.jsonl"
    p = subprocess.Popen([str(SIM), "seat", "--transport", "canopen", "--bus", f"unix:{sock}", "--truth", str(truth)],
                         stdout=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    assert p.stdout.readline().startswith("can unix:")
    bus = UnixCanBus.connect(str(sock))
    net = canopen.Network(bus)
    net.connect()
    yield net, truth
    net.disconnect()
    p.send_signal(signal.SIGTERM)
    p.wait(timeout=5)


def test_canopen_master_drives_our_cia402_emulator(emulator):
    net, truth = emulator
    node = canopen.RemoteNode(1, canopen.ObjectDictionary())
    net.add_node(node)
    assert u(node.sdo.upload(0x1000, 0)) == 0x00020192        # CiA 402 device type
    assert u(node.sdo.upload(0x6502, 0)) & 0x81 == 0x81         # PP and CSP supported
    node.sdo.download(0x1017, 0, struct.pack("<H", 50))         # producer heartbeat
    node.nmt.wait_for_heartbeat(timeout=1.0)
    assert node.nmt.state == "PRE-OPERATIONAL"
    with pytest.raises(canopen.SdoAbortedError) as e:
        node.sdo.download(0x6060, 0, b"\x05")                    # no such mode here
    assert e.value.code == 0x06090030
    with pytest.raises(canopen.SdoAbortedError) as e:
        node.sdo.upload(0x2000, 0)
    assert e.value.code == 0x06020000
    with pytest.raises(canopen.SdoAbortedError) as e:
        node.sdo.download(0x1600, 1, struct.pack("<L", 0x60400010))  # mapping while the PDO is on
    assert e.value.code == 0x08000022
    node.sdo.download(0x6060, 0, b"\x08")
    assert u(node.sdo.upload(0x6061, 0)) == 8
    node.sdo.download(0x1800, 2, b"\x01")                        # TPDO1 on every SYNC
    for cw, want in ((0x06, 0x21), (0x07, 0x23), (0x0F, 0x27)):   # the 402 walk by SDO
        node.sdo.download(0x6040, 0, struct.pack("<H", cw))
        assert u(node.sdo.upload(0x6041, 0)) & 0x6F == want
    node.nmt.state = "OPERATIONAL"
    node.nmt.wait_for_heartbeat(timeout=1.0)
    assert node.nmt.state == "OPERATIONAL"
    roll = canopen.RemoteNode(2, canopen.ObjectDictionary())      # the roll drive must be enabled too
    net.add_node(roll)
    roll.sdo.download(0x6060, 0, b"\x08")
    for cw in (0x06, 0x07, 0x0F):
        roll.sdo.download(0x6040, 0, struct.pack("<H", cw))
    roll.nmt.state = "OPERATIONAL"
    tpdos = []
    net.subscribe(0x181, lambda can_id, data, ts: tpdos.append(bytes(data)))
    for _ in range(60):                                          # CSP: 12 deg on pitch, one SYNC per 10 ms
        net.send_message(0x201, struct.pack("<Hl", 0x0F, 12000))
        net.send_message(0x202, struct.pack("<Hl", 0x0F, 0))
        net.sync.transmit()
        time.sleep(0.01)
    time.sleep(0.3)
    assert tpdos and all(len(t) == 6 for t in tpdos)
    sw, pos = struct.unpack("<Hl", tpdos[-1])
    assert sw & 0x6F == 0x27 and sw & 0x8000                     # enabled, homed
    assert pos > 6000                                            # well on its way to 12 deg
    rows = [json.loads(l) for l in truth.read_text().splitlines() if l]
    assert rows[-1]["target_pitch_deg"] == pytest.approx(12.0)
    assert pos / 1000 == pytest.approx(max(r["pitch_deg"] for r in rows), abs=1.5)


def make_od():
    """The objects a CiA 402 drive offers the seat driver, typed."""
    od = canopen.ObjectDictionary()
    OD = canopen.objectdictionary

    def var(index, sub, dtype, value, name="v"):
        v = OD.ODVariable(name, index, sub)
        v.data_type, v.access_type, v.default = dtype, "rw", value
        return v

    def record(index, members):
        r = OD.ODRecord(f"r{index:04x}", index)
        for sub, dtype, value in members:
            r.add_member(var(index, sub, dtype, value, f"s{sub}"))
        od.add_object(r)

    for index, dtype, value in ((0x1017, OD.UNSIGNED16, 0), (0x6060, OD.INTEGER8, 0), (0x6061, OD.INTEGER8, 0),
                                (0x6040, OD.UNSIGNED16, 0), (0x6041, OD.UNSIGNED16, 0x0040),
                                (0x6064, OD.INTEGER32, 1500), (0x6502, OD.UNSIGNED32, 0x81)):
        od.add_object(var(index, 0, dtype, value))
    record(0x1016, [(0, OD.UNSIGNED8, 1), (1, OD.UNSIGNED32, 0)])
    record(0x60C2, [(0, OD.UNSIGNED8, 2), (1, OD.UNSIGNED8, 0), (2, OD.INTEGER8, 0)])
    record(0x607D, [(0, OD.UNSIGNED8, 2), (1, OD.INTEGER32, 0), (2, OD.INTEGER32, 0)])
    for comm, mapping in ((0x1400, 0x1600), (0x1800, 0x1A00)):
        record(comm, [(0, OD.UNSIGNED8, 5), (1, OD.UNSIGNED32, 0), (2, OD.UNSIGNED8, 255), (5, OD.UNSIGNED16, 0)])
        record(mapping, [(0, OD.UNSIGNED8, 0), (1, OD.UNSIGNED32, 0), (2, OD.UNSIGNED32, 0)])
    return od


def test_our_driver_sets_up_drives_served_by_canopen_localnode(tmp_path):
    need_sim()
    path = str(tmp_path / "bus.sock")
    lsock = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    lsock.bind(path)
    lsock.listen(1)
    drv = subprocess.Popen(
        [str(SIM), "drive", "--adaptor",
         f'{{driver="seat_canopen", bus="unix:{path}", nodes=[1, 2], enable_timeout_ms=300, sdo_timeout_ms=300}}',
         "--seconds", "1.5"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=die_with_parent)
    lsock.settimeout(5)
    conn, _ = lsock.accept()
    net = canopen.Network(UnixCanBus(conn))
    writes, frames = [], []
    nodes = []
    for nid in (1, 2):
        n = canopen.LocalNode(nid, make_od())
        n.add_write_callback(lambda index, subindex, od, data, nid=nid: writes.append((nid, index, subindex, bytes(data))))
        net.add_node(n)
        nodes.append(n)
    net.listeners.append(type("Tap", (can.Listener,), {"on_message_received": lambda self, m: frames.append(m)})())
    net.connect()
    try:
        out, err = drv.communicate(timeout=20)
    finally:
        net.disconnect()
        lsock.close()
    mine = [(i, s, d) for n, i, s, d in writes if n == 1]
    assert (0x1017, 0, struct.pack("<H", 100)) in mine
    assert (0x1016, 1, struct.pack("<L", (127 << 16) | 300)) in mine
    assert (0x6060, 0, b"\x08") in mine
    assert (0x60C2, 1, b"\x0a") in mine and (0x60C2, 2, b"\xfd") in mine
    assert (0x607D, 1, struct.pack("<l", -30000)) in mine and (0x607D, 2, struct.pack("<l", 30000)) in mine
    order = [(i, s, d) for i, s, d in mine if i in (0x1400, 0x1600)]
    assert order == [(0x1400, 1, struct.pack("<L", 0x80000201)), (0x1600, 0, b"\x00"),
                     (0x1600, 1, struct.pack("<L", 0x60400010)), (0x1600, 2, struct.pack("<L", 0x607A0020)),
                     (0x1600, 0, b"\x02"), (0x1400, 2, b"\x01"), (0x1400, 1, struct.pack("<L", 0x201))]
    assert any(n == 2 and i == 0x6060 for n, i, _, _ in writes)  # the roll drive too
    # After the set-up: NMT start, then the controlword walk begins with
    # shutdown (0x0006) at the position canopen reported (1500 counts).
    nmt = [bytes(m.data) for m in frames if m.arbitration_id == 0]
    assert b"\x01\x01" in nmt and b"\x01\x02" in nmt
    rpdo = [struct.unpack("<Hl", bytes(m.data)) for m in frames if m.arbitration_id == 0x201]
    assert rpdo and rpdo[0] == (0x0006, 1500)
    # No TPDOs ever come from these drives: the driver gives up on enabling, clearly.
    assert "lost" in err and "not enabled" not in out

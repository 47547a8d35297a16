"""Commands to devices over the daemon's binary command socket (RUNTIME/command).

    import fovea
    with fovea.CommandChannel() as ch:           # $FOVEA_RUNTIME_DIR or the default folder
        r = ch.set_target("seat", [10.0, -5.0])  # one value per declared axis, in its unit
        if r.refused:
            print(r.reason)
        ch.stop("seat")

One fovea_command packet per call, one fovea_command_reply back (protocol/fovea_command.h,
docs/protocol.md "Commands"). Needs the operator role.
"""

import math
import os
import socket
import struct
from typing import NamedTuple, Sequence

from .errors import ArgumentError, NoDaemonError, ProtocolError
from .names import resolve_runtime_dir

MAGIC = 0x444D4346
VERSION = 1
MAX_AXES = 8
SET_TARGET, STOP, NEUTRAL, RELEASE = 1, 2, 3, 4
ACQUIRE, BURST, CUE = 5, 6, 7                        # seat ops (protocol/fovea_seat.h)
ACCEPTED, CLAMPED, REFUSED = 0, 1, 2
ERRORS = {0: "ok", 1: "malformed", 2: "unknown_device", 3: "unsupported", 4: "permission", 5: "busy",
          6: "device_down", 7: "queue_full"}

_COMMAND = struct.Struct("<IHHIIQ32s8d")             # 120 bytes
_REPLY = struct.Struct("<IHHIIQQII8d96s")            # 200 bytes
assert _COMMAND.size == 120 and _REPLY.size == 200


class CommandReply(NamedTuple):
    status: int          # ACCEPTED, CLAMPED or REFUSED
    error: str           # "ok", "busy", ...
    reason: str
    applied: tuple       # the target as sent to the device
    command_seq: int     # reported back in the device's state records
    client_seq: int

    @property
    def accepted(self):
        return self.status != REFUSED

    @property
    def clamped(self):
        return self.status == CLAMPED

    @property
    def refused(self):
        return self.status == REFUSED


def decode_reply(data: bytes) -> CommandReply:
    if len(data) < _REPLY.size:
        raise ProtocolError(f"command reply of {len(data)} bytes (expected {_REPLY.size})")
    (magic, version, status, _size, error, client_seq, command_seq, n, _r, *rest) = _REPLY.unpack_from(data)
    if magic != MAGIC or version != VERSION:
        raise ProtocolError(f"bad command reply magic {magic:#x} or version {version}")
    applied, reason = rest[:MAX_AXES], rest[MAX_AXES]
    return CommandReply(status, ERRORS.get(error, str(error)), reason.split(b"\0")[0].decode("utf-8", "replace"),
                        tuple(applied[:min(n, MAX_AXES)]), command_seq, client_seq)


class CommandChannel:
    def __init__(self, runtime_dir=None, timeout=2.0):
        path = os.path.join(resolve_runtime_dir(runtime_dir), "command")
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self._sock.settimeout(timeout)
        try:
            self._sock.connect(path)
        except OSError as e:
            self._sock.close()
            raise NoDaemonError(f"cannot connect to {path}: {e.strerror}") from None
        self._seq = 0

    def send(self, device: str, op: int, target: Sequence[float] = ()) -> CommandReply:
        name = device.encode()
        if not name or len(name) > 31:
            raise ArgumentError(f"device name {device!r} must be 1 to 31 bytes")
        values = [float(v) for v in target]
        if len(values) > MAX_AXES or any(not math.isfinite(v) for v in values):
            raise ArgumentError(f"target must be at most {MAX_AXES} finite numbers")
        self._seq += 1
        pkt = _COMMAND.pack(MAGIC, VERSION, op, _COMMAND.size, len(values), self._seq, name,
                            *(values + [0.0] * (MAX_AXES - len(values))))
        self._sock.send(pkt)
        reply = decode_reply(self._sock.recv(1024))
        if reply.client_seq != self._seq:
            raise ProtocolError(f"command reply for {reply.client_seq}, expected {self._seq}")
        return reply

    def set_target(self, device, target):
        return self.send(device, SET_TARGET, target)

    def stop(self, device):
        return self.send(device, STOP)

    def neutral(self, device):
        return self.send(device, NEUTRAL)

    def release(self, device):
        return self.send(device, RELEASE)

    # The motion seat (docs/seat.md). The lease is this channel's connection:
    # keep sending within the seat's watchdog (acquire() again is a keepalive
    # that moves nothing) or the seat returns to neutral.
    def acquire(self, seat):
        return self.send(seat, ACQUIRE)

    def move(self, seat, pitch_deg, roll_deg):
        return self.send(seat, SET_TARGET, (pitch_deg, roll_deg))

    def burst(self, seat, pitch_deg, roll_deg, peak_accel_dps2=0.0, duration_s=0.0):
        """A shaped burst toward (pitch, roll); reply.applied[2] is the planned duration (s)."""
        return self.send(seat, BURST, (pitch_deg, roll_deg, peak_accel_dps2, duration_s))

    def cue(self, seat, specific_force, angular_velocity=(0.0, 0.0, 0.0)):
        """Motion cueing: specific force m/s^2 (x fwd, y left, z up), angular velocity rad/s."""
        return self.send(seat, CUE, tuple(specific_force) + tuple(angular_velocity))

    def close(self):
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

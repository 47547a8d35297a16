"""A python-can bus over the seat's Unix test bus (adaptors/seat/canopen/
can_bus.h): one struct can_frame (16 bytes: id u32, len u8, 3 pad, data[8])
per SOCK_SEQPACKET packet, the bytes SocketCAN carries. It lets the canopen
package talk to fovea's CANopen emulator and driver on a kernel without CAN."""

import select
import socket
import struct
import time

import can

FRAME = struct.Struct("<IB3x8s")


class UnixCanBus(can.BusABC):
    """sock: a connected AF_UNIX SOCK_SEQPACKET socket (the driver's or the emulator's peer)."""

    def __init__(self, sock, **kwargs):
        self.sock = sock
        self.peer_gone = False
        self.channel_info = "fovea unix CAN bus"
        super().__init__(channel="unix", **kwargs)

    @classmethod
    def connect(cls, path):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        s.connect(path)
        return cls(s)

    def send(self, msg, timeout=None):
        if self.peer_gone:
            return  # nobody left on the bus: the frame goes nowhere, as on a bare CAN line
        self.sock.send(FRAME.pack(msg.arbitration_id, msg.dlc, bytes(msg.data).ljust(8, b"\0")))

    def _recv_internal(self, timeout):
        if self.peer_gone:
            time.sleep(timeout or 0)
            return None, False
        r, _, _ = select.select([self.sock], [], [], timeout)
        if not r:
            return None, False
        data = self.sock.recv(16)
        if not data:  # the peer hung up (a driver reconnecting): no more frames
            self.peer_gone = True
            return None, False
        if len(data) != 16:
            raise can.CanOperationError(f"a {len(data)}-byte packet is no struct can_frame")
        can_id, dlc, payload = FRAME.unpack(data)
        return can.Message(arbitration_id=can_id, is_extended_id=False, dlc=dlc, data=payload[:dlc],
                           timestamp=time.time()), False

    def shutdown(self):
        super().shutdown()
        self.sock.close()

"""A hand-built segment in /dev/shm, written with the protocol's ring algorithm
(fovea_ring.h) from the test, for reader tests with exactly known contents."""

import mmap
import os
import struct
import time

import numpy as np

import fovea.protocol as P
from fovea.futex import futex_wake
from fovea.names import SHM_DIR, shm_name

RING_OFFSET = 1728  # header rounded up to 64
SLOT = 192


class FakeSegment:
    def __init__(self, runtime_dir, slot_count=8, generation=0x1234, **header):
        self.name = shm_name(str(runtime_dir))
        self.path = SHM_DIR + self.name
        self.slot_count = slot_count
        self.size = RING_OFFSET + SLOT * slot_count
        flat = {"magic": P.SHM_MAGIC, "version": P.PROTOCOL_VERSION, "header_size": P.SHM_HEADER.size,
                "segment_size": self.size, "generation": generation, "start_ns": 1, "heartbeat_ns": 1,
                "state": P.SHM_STATE_RUNNING, "stream_count": 1, "daemon_pid": os.getpid(),
                "streams[0].stream_id": 0, "streams[0].record_type": P.REC_GAZE,
                "streams[0].record_size": P.GAZE_SAMPLE.size, "streams[0].slot_size": SLOT,
                "streams[0].slot_count": slot_count, "streams[0].flags": P.STREAM_ACTIVE,
                "streams[0].ring_offset": RING_OFFSET, "streams[0].name": "gaze"}
        flat.update(header)
        self.header = P.encode(P.SHM_HEADER, P.from_flat(P.SHM_HEADER, flat))
        try:
            os.unlink(self.path)
        except FileNotFoundError:
            pass
        fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o600)
        os.ftruncate(fd, self.size)
        self.mm = mmap.mmap(fd, self.size)
        os.close(fd)
        self.mm[: len(self.header)] = self.header
        self.u64 = memoryview(self.mm).cast("Q")
        self.u32 = memoryview(self.mm).cast("I")
        desc = P.SHM_HEADER.offset("streams")
        self.ws = (desc + P.STREAM_DESC.offset("write_seq")) // 8
        self.nt = (desc + P.STREAM_DESC.offset("notify")) // 4
        self.hb = P.SHM_HEADER.offset("heartbeat_ns") // 8
        self.notify_addr = np.frombuffer(self.mm, np.uint8).ctypes.data + self.nt * 4

    @staticmethod
    def record(seq, x=0.5):
        eye = {"x_norm": x, "y_norm": 0.5, "x_px": x * 1920, "y_px": 540.0, "pupil_mm": 3.0,
               "pos_mm": [0.0] * 3, "distance_mm": 600.0, "raw": [0.0, 0.0], "valid": P.EYE_GAZE}
        d = {"h": {"type": P.REC_GAZE, "size": P.GAZE_SAMPLE.size, "device_id": 1, "flags": 0, "seq": seq,
                   "t_host_ns": 1000 + seq, "t_device_ns": P.TIME_NONE},
             "eye": [eye, eye], "source_seq": seq}
        return P.encode_record(d)

    def slot_lock_index(self, seq):
        return (RING_OFFSET + (seq % self.slot_count) * SLOT) // 8

    def publish(self, seq=None, wake=True):
        """fovea_ring_write: lock 2n+1, record, lock 2n+2, write_seq, notify."""
        seq = self.u64[self.ws] if seq is None else seq
        li = self.slot_lock_index(seq)
        self.u64[li] = 2 * seq + 1
        off = li * 8 + 8
        self.mm[off: off + P.GAZE_SAMPLE.size] = self.record(seq, x=(seq % 100) / 100)
        self.u64[li] = 2 * seq + 2
        self.u64[self.ws] = seq + 1
        self.u32[self.nt] = (self.u32[self.nt] + 1) & 0xFFFFFFFF
        self.beat()
        if wake:
            futex_wake(self.notify_addr, 1 << 30)
        return seq

    def beat(self):
        """The heartbeat a live daemon keeps moving."""
        self.u64[self.hb] = time.monotonic_ns()

    def set_state(self, state):
        off = P.SHM_HEADER.offset("state")
        self.mm[off: off + 4] = struct.pack("<I", state)

    def close(self, unlink=True):
        self.u64.release()
        self.u32.release()
        if unlink:
            try:
                os.unlink(self.path)
            except FileNotFoundError:
                pass

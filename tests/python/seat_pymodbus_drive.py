"""A third-party Modbus TCP servo drive made of pymodbus (not our code): the
default seat register map of docs/seat.md, an ideal rate-limited axis per
target, and a record of what its client did. Run as
    python seat_pymodbus_drive.py PORT_FILE REPORT_FILE
It writes the port it listens on to PORT_FILE, and on SIGTERM what it saw
(comm timeout, heartbeat, enable coil history, last targets) to REPORT_FILE."""

import asyncio
import json
import signal
import socket
import sys

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import ServerAsyncStop, StartAsyncTcpServer

HR, IR, CO = 3, 4, 1  # pymodbus function-code names of the tables
RATE_COUNTS_PER_TICK = 50  # 0.5 deg per 10 ms = 50 deg/s


def s16(v):
    return v - 65536 if v >= 32768 else v


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


async def plant(ctx, seen):
    actual = [0, 0]
    while True:
        await asyncio.sleep(0.01)
        dev = ctx[0]
        hr = dev.getValues(HR, 0, count=4)
        enabled = bool(dev.getValues(CO, 0, count=1)[0])
        seen["comm_timeout_ms"] = max(seen["comm_timeout_ms"], hr[3])
        seen["heartbeat_max"] = max(seen["heartbeat_max"], hr[2])
        if enabled:
            seen["enabled_ever"] = True
        seen["enabled_now"] = enabled
        seen["targets"] = [s16(hr[0]), s16(hr[1])]
        if enabled:
            for i in range(2):
                d = s16(hr[i]) - actual[i]
                actual[i] += max(-RATE_COUNTS_PER_TICK, min(RATE_COUNTS_PER_TICK, d))
        status = (1 if enabled else 0) | 2  # enabled, homed
        dev.setValues(IR, 0, [actual[0] & 0xFFFF, actual[1] & 0xFFFF, status, 0])


async def main(port_file, report_file):
    # zero_mode: protocol address a is block index a (no pymodbus +1 shift).
    dev = ModbusSlaveContext(
        hr=ModbusSequentialDataBlock(0, [0] * 100),
        ir=ModbusSequentialDataBlock(0, [0] * 100),
        co=ModbusSequentialDataBlock(0, [0] * 100),
        di=ModbusSequentialDataBlock(0, [0] * 100),
        zero_mode=True,
    )
    ctx = ModbusServerContext(slaves=dev, single=True)
    seen = {"comm_timeout_ms": 0, "heartbeat_max": 0, "enabled_ever": False, "enabled_now": False, "targets": [0, 0]}
    port = free_port()
    loop = asyncio.get_running_loop()

    def finish():
        with open(report_file, "w") as f:
            json.dump(seen, f)
        asyncio.ensure_future(ServerAsyncStop())

    loop.add_signal_handler(signal.SIGTERM, finish)
    task = asyncio.ensure_future(plant(ctx, seen))
    task.add_done_callback(lambda t: t.cancelled() or t.exception() and print(f"plant failed: {t.exception()!r}", file=sys.stderr))
    server = asyncio.ensure_future(StartAsyncTcpServer(context=ctx, address=("127.0.0.1", port)))
    await asyncio.sleep(0.3)
    with open(port_file, "w") as f:
        f.write(str(port))
    await server
    task.cancel()


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1], sys.argv[2]))

"""One request/reply exchange over a connected UDP socket, shared by the
subscriber's handshake and the stream listing (libfovea's udp_exchange in
clients/c/src/udp_socket.*): send, listen for the answer, try again after a
quiet wait. Clock sync keeps its own loop: it stamps each reply at its recv."""

from __future__ import annotations

import select
import socket
import time
from typing import Any, Callable, Optional

from . import protocol as P

TRIES = 3  # three tries of 300 ms: a missing daemon is an error within a second
WAIT_S = 0.3
AGAIN = object()  # take()'s answer when it has asked again itself (a challenge answered): the wait starts over


def send(sock: socket.socket, data: bytes) -> None:
    try:
        sock.send(data)
    except ConnectionRefusedError:
        sock.send(data)  # that was an earlier try's ICMP error, reported now; this one goes out


def exchange(sock: socket.socket, request: Callable[[], None], take: Callable[[bytes], Any],
             wait: float = WAIT_S, tries: int = TRIES) -> Optional[Any]:
    """Calls request() (which sends) up to `tries` times, each followed by up
    to `wait` s of listening. take(datagram) returns the answer, which is
    returned; None for a datagram that is not it (a late reply to an earlier
    request, stray data); AGAIN when it has sent anew; or raises for a
    refusal. None when no try was answered."""
    for _ in range(tries):
        request()
        until = time.monotonic() + wait
        while (left := until - time.monotonic()) > 0:
            if not select.select([sock], [], [], left)[0]:
                continue
            try:
                data = sock.recv(P.DGRAM_MAX + 64)
            except ConnectionRefusedError:
                continue  # ICMP port unreachable: nobody there (yet)
            got = take(data)
            if got is AGAIN:
                until = time.monotonic() + wait
            elif got is not None:
                return got
    return None

"""A scripted stand-in for the daemon's UDP port in the client tests: a real
socket on loopback and a thread that hands every datagram it receives,
decoded, to the subclass's answer(); peers(Cls) is the fixture factory that
closes what a test made."""

import socket
import threading

import fovea.protocol as P


class UdpPeer:
    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.client = None  # where the last subscribe came from: data goes there
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def answer(self, d: dict, data: bytes, addr) -> None:
        """One decoded datagram d (its bytes: data) from addr."""
        raise NotImplementedError

    def _run(self):
        while not self.stop.is_set():
            try:
                data, addr = self.sock.recvfrom(2048)
            except socket.timeout:
                continue
            self.answer(P.decode_datagram(data), data, addr)

    def close(self):
        self.stop.set()
        self.thread.join()
        self.sock.close()


def peers(cls):
    """Fixture body: yields make(*args, **kw) -> cls(...), closing each after the test."""
    made = []

    def make(*a, **kw):
        made.append(cls(*a, **kw))
        return made[-1]

    yield make
    for p in made:
        p.close()

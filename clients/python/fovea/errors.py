"""Exceptions of the Fovea client; each mirrors one libfovea fovea_result."""


class FoveaError(Exception):
    """Base of every error this package raises."""


class NoDaemonError(FoveaError):
    """No segment or control socket: the daemon is not running (FOVEA_ERR_NO_DAEMON)."""


class ProtocolError(FoveaError):
    """Magic or version mismatch, inconsistent segment, malformed data (FOVEA_ERR_PROTOCOL)."""


class FoveaTimeout(FoveaError, TimeoutError):
    """Nothing arrived within the timeout (FOVEA_ERR_TIMEOUT)."""


class NoDataError(FoveaError):
    """The stream has no record yet (FOVEA_ERR_NO_DATA)."""


class DaemonError(FoveaError):
    """The daemon answered {"ok":false,...} (FOVEA_ERR_DAEMON); .reply holds the answer."""

    def __init__(self, message: str, reply=None):
        super().__init__(message)
        self.reply = reply


class ArgumentError(FoveaError, ValueError):
    """A bad argument: unknown stream, wrong type (FOVEA_ERR_ARGUMENT)."""


class DaemonStaleError(FoveaError):
    """The daemon's heartbeat stopped: stopped (SIGSTOP) or hung (FOVEA_ERR_STALE)."""

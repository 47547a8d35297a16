"""Fovea client: read the daemon's streams over shared memory or UDP.

    import fovea
    c = fovea.Client()                      # $FOVEA_RUNTIME_DIR or the default folder
    c.subscribe("gaze.filtered")            # derived streams run while someone needs them
    r = c.reader("gaze.filtered")
    while r.wait(0.1):
        batch, lost = r.read_new()          # numpy structured array, records lost
        x = batch["eye"][:, fovea.protocol.EYE_LEFT]["x_norm"]

Pure Python over mmap, struct and numpy; no compiled extension.
"""

from . import protocol  # noqa: F401
from .client import Client  # noqa: F401
from .clock import ClockEstimate, ClockSync  # noqa: F401
from .command import CommandChannel, CommandReply  # noqa: F401
from .errors import (ArgumentError, DaemonError, FoveaError, FoveaTimeout, NoDaemonError,  # noqa: F401
                     NoDataError, ProtocolError, DaemonStaleError)
from .names import default_runtime_dir, shm_name  # noqa: F401
from .predict import GazeEstimate, predict_gaze  # noqa: F401
from .reader import Reader  # noqa: F401
from .udp import UdpSubscriber  # noqa: F401
from .udp_streams import StreamList, udp_streams  # noqa: F401

__version__ = "0.1.0"

"""Test recordings: a minimal XDF 1.0 writer (file header, stream headers with
channel labels, one samples chunk per stream, double64 values; the layout of
the XDF specification, read back by pyxdf) and synthetic sessions of known
fixations, with the streams and channel labels `fovea record` writes
(sessions/channels/record_channels.cpp): events, gaze.3d and head, a subset
of their channels (readers find channels by label)."""

import struct

import numpy as np

from fovea import protocol as P


def _chunk(tag, content):
    body = struct.pack("<H", tag) + content
    return struct.pack("<BQ", 8, len(body)) + body


def _header_xml(name, stype, labels):
    chans = "".join(f"<channel><label>{l}</label></channel>" for l in labels)
    return (f"<?xml version=\"1.0\"?><info><name>{name}</name><type>{stype}</type>"
            f"<channel_count>{len(labels)}</channel_count><nominal_srate>0</nominal_srate>"
            f"<channel_format>double64</channel_format><source_id>test-{name}</source_id>"
            f"<desc><channels>{chans}</channels></desc></info>").encode()


def write_xdf(path, streams):
    """streams: list of (name, type, labels, stamps_s (n,), values (n, channels))."""
    out = [b"XDF:", _chunk(1, b"<?xml version=\"1.0\"?><info><version>1.0</version></info>")]
    for sid, (name, stype, labels, stamps, values) in enumerate(streams, 1):
        out.append(_chunk(2, struct.pack("<I", sid) + _header_xml(name, stype, labels)))
        if len(stamps):
            samples = [struct.pack("<BQ", 8, len(stamps))]
            for t, row in zip(stamps, np.asarray(values, float)):
                samples.append(struct.pack("<Bd", 8, t) + struct.pack(f"<{len(labels)}d", *row))
            out.append(_chunk(3, struct.pack("<I", sid) + b"".join(samples)))
    with open(path, "wb") as f:
        f.write(b"".join(out))


EVENT_LABELS = ["seq", "t_host_ns", "event_type", "phase", "eye", "onset_ns", "offset_ns", "amplitude_deg",
                "peak_velocity_dps", "duration_ms", "centroid_x_norm", "centroid_y_norm", "centroid_x_px",
                "centroid_y_px"]
G3D_LABELS = ["seq", "t_host_ns", "flags", "world_x", "world_y", "world_z", "depth_m"]
HEAD_LABELS = ["seq", "t_host_ns", "position_x", "position_y", "position_z", "orientation_w", "orientation_x",
               "orientation_y", "orientation_z"]


def fixation_session(path, fixations, screen=(1280, 720), head=None, t0_ns=1_000_000_000_000, gap_ms=40,
                     with_events=True, with_gaze3d=True, rate_hz=250):
    """fixations: rows (x_px, y_px, duration_s[, wx, wy, wz]). Writes onset and
    offset event records per fixation (a saccade record between), and gaze.3d at
    rate_hz whose world point sits on each fixation's world point."""
    fix = np.asarray(fixations, float)
    events, g3d, t = [], [], t0_ns
    seq = 0
    for k, row in enumerate(fix):
        x, y, dur = row[:3]
        on, off = t, t + int(dur * 1e9)
        base = [x / screen[0], y / screen[1], x, y]
        events.append([seq, on, P.EVENT_FIXATION, P.PHASE_ONSET, 2, on, np.nan, np.nan, np.nan, np.nan] + base)
        events.append([seq + 1, off, P.EVENT_FIXATION, P.PHASE_OFFSET, 2, on, off, 0.1, 5.0, dur * 1000] + base)
        seq += 2
        if len(row) >= 6:
            for ts in np.arange(on, off, 1e9 / rate_hz):
                g3d.append([len(g3d), ts, P.G3D_VALID | P.G3D_WORLD, *row[3:6], 1.0])
        t = off + gap_ms * 1_000_000
        if k + 1 < len(fix):
            events.append([seq, t, P.EVENT_SACCADE, P.PHASE_OFFSET, 2, off, t, 5.0, 300.0, gap_ms] + [np.nan] * 4)
            seq += 1
    streams = []
    if with_events:
        ev = np.array(events, float)
        streams.append(("events", "Markers", EVENT_LABELS, ev[:, 1] / 1e9, ev))
    if with_gaze3d and g3d:
        g = np.array(g3d, float)
        streams.append(("gaze.3d", "Gaze", G3D_LABELS, g[:, 1] / 1e9, g))
    if head is not None:
        h = np.asarray(head, float)
        ts = t0_ns + np.arange(len(h)) * 20_000_000
        rows = np.column_stack([np.arange(len(h)), ts, h, np.tile([1, 0, 0, 0], (len(h), 1))])
        streams.append(("head", "MoCap", HEAD_LABELS, ts / 1e9, rows))
    write_xdf(path, streams)

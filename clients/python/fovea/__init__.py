"""Fovea client: read the daemon's streams over shared memory or UDP."""

#!/usr/bin/env bash
# make view: the reference renderer live against the synthetic tracker.
# With a display: a window (and the observer view); without one: renders
# FRAMES frames headless through the daemon's gaze and writes PNGs.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${SCENE:-room}
bin=build/bin
. scripts/lib/daemon.sh
start_daemon '[udp]
port = 0

[[device]]
name = "synthetic"
driver = "synthetic"
mode = "random"
rate_hz = 250
noise_deg = 0.3'
export FOVEA_RUNTIME_DIR=$runtime
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  view_args=(--scene "$scene" --gaze daemon --observer)
  # VIEW_ARGS: extra fovea-view options, e.g. "--exposure --afterimages" or "--stereo sbs".
  read -r -a extra <<< "${VIEW_ARGS:-}"
  view_args+=("${extra[@]}")
  [ -n "${FRAMES:-}" ] && view_args+=(--frames "$FRAMES")
  "$bin/fovea-view" "${view_args[@]}"
else
  out=build/view-$scene.png
  read -r -a extra <<< "${VIEW_ARGS:-}"
  "$bin/fovea-view" --headless --scene "$scene" --gaze daemon --frames "${FRAMES:-90}" --fps 30 \
    --out "$out" --observer-out "build/view-$scene-observer.png" "${extra[@]}"
  echo "no display: rendered ${FRAMES:-90} frames headless; last frame in $out and build/view-$scene-observer.png"
fi

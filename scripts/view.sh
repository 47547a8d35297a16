#!/usr/bin/env bash
# make view: the reference renderer live against the synthetic tracker.
# With a display: a window (and the observer view); without one: renders
# FRAMES frames headless through the daemon's gaze and writes PNGs.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${SCENE:-room}
bin=build/bin
runtime=$(mktemp -d /tmp/fovea-view-XXXXXX)
cat > "$runtime/view.toml" <<'TOML'
[udp]
port = 0

[[device]]
name = "synthetic"
driver = "synthetic"
mode = "random"
rate_hz = 250
noise_deg = 0.3
TOML
"$bin/fovead" --config "$runtime/view.toml" --runtime-dir "$runtime" --quiet &
daemon=$!
trap 'kill $daemon 2>/dev/null || true; wait $daemon 2>/dev/null || true; rm -rf "$runtime"' EXIT INT TERM
for _ in $(seq 100); do "$bin/fovea" status --runtime-dir "$runtime" >/dev/null 2>&1 && break; sleep 0.05; done
export FOVEA_RUNTIME_DIR=$runtime
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  exec_args=(--scene "$scene" --gaze daemon --observer)
  [ -n "${FRAMES:-}" ] && exec_args+=(--frames "$FRAMES")
  "$bin/fovea-view" "${exec_args[@]}"
else
  out=build/view-$scene.png
  "$bin/fovea-view" --headless --scene "$scene" --gaze daemon --frames "${FRAMES:-90}" --fps 30 \
    --out "$out" --observer-out "build/view-$scene-observer.png"
  echo "no display: rendered ${FRAMES:-90} frames headless; last frame in $out and build/view-$scene-observer.png"
fi

#!/usr/bin/env bash
# make demo: fovead with the synthetic tracker in a private runtime folder,
# live raw and filtered gaze in the terminal. Ctrl-C stops; a DURATION > 0
# (seconds) stops by itself.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-0}
bin=build/bin
runtime=$(mktemp -d /tmp/fovea-demo-XXXXXX)
cfg=$runtime/demo.toml
cat > "$cfg" <<'TOML'
# Demo: a random scanpath (fixations, saccades, blinks) with 0.3 deg noise.
[udp]
port = 0

[[device]]
name = "synthetic"
driver = "synthetic"
mode = "random"
rate_hz = 60
noise_deg = 0.3
TOML

"$bin/fovead" --config "$cfg" --runtime-dir "$runtime" --quiet &
daemon=$!
cleanup() {
  kill "$daemon" 2>/dev/null || true
  wait "$daemon" 2>/dev/null || true
  rm -rf "$runtime"
}
trap cleanup EXIT INT TERM

for _ in $(seq 100); do
  "$bin/fovea" status --runtime-dir "$runtime" >/dev/null 2>&1 && break
  sleep 0.05
done
"$bin/fovea" status --runtime-dir "$runtime"
echo
echo "Live raw and filtered gaze (pixels of a 1920x1080 screen). Ctrl-C stops."
tail_args=(tail gaze,gaze.filtered --runtime-dir "$runtime")
[ "$duration" != 0 ] && tail_args+=(--seconds "$duration")
"$bin/fovea" "${tail_args[@]}"

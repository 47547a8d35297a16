#!/usr/bin/env bash
# fovea-view's foveal error at display time, with and without gaze prediction
# (issue 13; docs/accuracy.md §7): a real fovead runs two synthetic trackers on
# the same observer path (same seed): "eye", with measurement noise, is the
# primary source (gaze, gaze.filtered, gaze.predicted); "truth", noise-free, is
# the ground truth. fovea-view renders the terrain live with focus and LOD on
# the gaze predicted PREDICT_MS ahead, and at every frame records the newest
# prediction, filtered and raw gaze; at exit it scores them against the truth
# at poll + L for several simulated render latencies L. JSON on stdout.
#   scripts/bench_display_gaze.sh [SECONDS=60] [PREDICT_MS=20] [NOISE_DEG=0.05] > display_error.json
# (KEEP_LOG=FILE keeps fovea-view's stderr.)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
predict=${2:-20}
noise=${3:-0.05}
bin=build/bin
. scripts/lib/daemon.sh
tracker() { # NAME NOISE PRIMARY
  printf '[[device]]\nname = "%s"\ndriver = "synthetic"\nmode = "random"\nrate_hz = 500\nseed = 7\nnoise_deg = %s\nprimary = %s\n\n' "$@"
}
start_daemon "$(printf '[udp]\nport = 0\n\n'; tracker eye "$noise" true; tracker truth 0 false)"
out=$(mktemp /tmp/fovea-display-XXXXXX.json)
FOVEA_RUNTIME_DIR=$runtime "$bin/fovea-view" --headless --scene terrain --size 320x180 --frames 1000000 \
  --gaze daemon --predict "$predict" --display-error "$out" > /dev/null 2> "$out.log" &
view=$!
sleep "$seconds"
kill -INT $view
wait $view || { cat "$out.log" >&2; exit 1; }
cat "$out"
[ -n "${KEEP_LOG:-}" ] && cp "$out.log" "$KEEP_LOG"; rm -f "$out" "$out.log"

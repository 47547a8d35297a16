#!/usr/bin/env bash
# make demo: fovead with the synthetic tracker in a private runtime folder,
# live raw and filtered gaze in the terminal. Ctrl-C stops; a DURATION > 0
# (seconds) stops by itself.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-0}
bin=build/bin
. scripts/lib/daemon.sh
# A random scanpath (fixations, saccades, blinks) with 0.3 deg noise.
start_daemon '[udp]
port = 0

[[device]]
name = "synthetic"
driver = "synthetic"
mode = "random"
rate_hz = 60
noise_deg = 0.3'
"$bin/fovea" status --runtime-dir "$runtime"
echo
echo "Live raw and filtered gaze (pixels of a 1920x1080 screen). Ctrl-C stops."
tail_args=(tail gaze,gaze.filtered --runtime-dir "$runtime")
[ "$duration" != 0 ] && tail_args+=(--seconds "$duration")
"$bin/fovea" "${tail_args[@]}"

#!/usr/bin/env bash
# fovea doctor names what is in the way, each with its fix, and exits 1:
# no daemon at all; then a running daemon whose device node the unit's
# DevicePolicy would not allow (/dev/null is a "mem" node) and that is not streaming,
# and whether it holds its CPU wake-latency request (held as root; not held,
# with the udev fix, where this user may not open /dev/cpu_dma_latency), and
# that its UDP port answers the stream listing.
set -euo pipefail
bin=$1
tmp=$(mktemp -d /tmp/fovea-doctor-XXXXXX)
pid=
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
rc=0; "$bin/fovea" doctor --runtime-dir "$tmp/none" > "$tmp/o1" || rc=$?
[ $rc -eq 1 ] || fail "no daemon: exit $rc"
grep -q "^FAIL  no control socket at $tmp/none/control" "$tmp/o1" || fail "$(cat "$tmp/o1")"
grep -q "^      fix: start fovead --runtime-dir $tmp/none" "$tmp/o1" || fail "$(cat "$tmp/o1")"
printf '[daemon]\ncpu_wake_latency_us = 5\n[udp]\nport = 0\n[[device]]\nname = "m"\ndriver = "mouse"\npath = "/dev/null"\n' > "$tmp/c.toml"
"$bin/fovead" --config "$tmp/c.toml" --runtime-dir "$tmp/run" 2> "$tmp/log" & pid=$!
for _ in $(seq 100); do [ -S "$tmp/run/control" ] && break; sleep 0.1; done
rc=0; "$bin/fovea" doctor --runtime-dir "$tmp/run" > "$tmp/o2" || rc=$?
[ $rc -eq 1 ] || fail "device problem: exit $rc: $(cat "$tmp/o2")"
grep -q "^ok    fovead .* answers on $tmp/run/control" "$tmp/o2" || fail "$(cat "$tmp/o2")"
grep -q "^ok    segment /dev/shm/fovea\..* readable" "$tmp/o2" || fail "$(cat "$tmp/o2")"
grep -q "^FAIL  device m: /dev/null is a mem node the service's DevicePolicy does not allow" "$tmp/o2" || fail "$(cat "$tmp/o2")"
grep -q "fix: sudo systemctl edit fovead   # add: DeviceAllow=char-mem rw" "$tmp/o2" || fail "$(cat "$tmp/o2")"
grep -q "^ok    UDP 127.0.0.1:[0-9]* answers (8 streams listed)" "$tmp/o2" || fail "$(cat "$tmp/o2")"
if [ -w /dev/cpu_dma_latency ]; then
  grep -q "^ok    cpu wake latency 5 us held through /dev/cpu_dma_latency" "$tmp/o2" || fail "$(cat "$tmp/o2")"
  "$bin/fovea" status --runtime-dir "$tmp/run" | grep -q "^cpu wake latency: 5 us held" || fail "fovea status: no request"
else
  grep -q "^FAIL  cpu_wake_latency_us = 5 is configured but not held: cannot open /dev/cpu_dma_latency" "$tmp/o2" \
    || fail "$(cat "$tmp/o2")"
  grep -q "fix: give group fovea the device with a udev rule" "$tmp/o2" || fail "$(cat "$tmp/o2")"
fi
echo "fovea doctor: ok"

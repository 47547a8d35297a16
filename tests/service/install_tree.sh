#!/usr/bin/env bash
# DESTDIR installs of everything: every file where it belongs, units that
# `systemd-analyze verify` accepts, an exposure score <= 1.5, sysusers and
# tmpfiles entries that the real tools apply to a scratch root, the udev
# helper on real descriptors, man pages without warnings, and a second
# prefix that reaches into the units. No systemd as PID 1 is needed.
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d /tmp/fovea-install-tree-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

dest=$tmp/dest
DESTDIR=$dest cmake --install "$build" --prefix /usr > "$tmp/install.log"

want=(
  usr/bin/fovead usr/bin/fovea usr/bin/fovea-sim usr/bin/fovea-decode usr/bin/fovea-probe
  usr/lib/libfovea.so.1 usr/lib/libfovea.so
  usr/include/fovea/fovea.h usr/include/fovea/fovea.hpp usr/include/fovea/fovea_protocol.h
  usr/lib/pkgconfig/fovea.pc usr/lib/cmake/Fovea/FoveaConfig.cmake usr/lib/cmake/Fovea/FoveaTargets.cmake
  usr/lib/python3/dist-packages/fovea/__init__.py usr/lib/python3/dist-packages/fovea/client.py
  usr/lib/systemd/system/fovead.service usr/lib/systemd/system/fovead.socket
  usr/lib/systemd/user/fovead.service usr/lib/systemd/user/fovead.socket
  usr/lib/sysusers.d/fovea.conf usr/lib/tmpfiles.d/fovea.conf usr/lib/udev/rules.d/70-fovea.rules
  usr/libexec/fovea/fovea-hid-usage-page
  etc/fovea/fovead.toml
  usr/share/man/man8/fovead.8 usr/share/man/man1/fovea.1 usr/share/man/man1/fovea-sim.1
  usr/share/doc/fovea/service.md
  usr/bin/fovea-plot usr/bin/fovea-compare usr/share/man/man1/fovea-plot.1 usr/share/man/man1/fovea-compare.1
)
if grep -q '^FOVEA_BUILD_RENDERER:BOOL=ON' "$build/CMakeCache.txt"; then
  want+=(usr/bin/fovea-view usr/share/man/man1/fovea-view.1)
fi
for f in "${want[@]}"; do [ -e "$dest/$f" ] || fail "install lacks $f"; done
[ -x "$dest/usr/libexec/fovea/fovea-hid-usage-page" ] || fail "udev helper not executable"
# Nothing from the build tree leaks into the installed files.
! grep -rIl "$build\|@FOVEA_" "$dest/usr/lib/systemd" "$dest/usr/lib/udev" "$dest/etc" || fail "unsubstituted paths"
grep -q '^ExecStart=/usr/bin/fovead --config /etc/fovea/fovead.toml --runtime-dir /run/fovea$' \
  "$dest/usr/lib/systemd/system/fovead.service" || fail "ExecStart of the system unit"
grep -q 'PROGRAM="/usr/libexec/fovea/fovea-hid-usage-page' "$dest/usr/lib/udev/rules.d/70-fovea.rules" \
  || fail "udev rule helper path"
echo "every file installed: ok (${#want[@]} files)"

# The default configuration is what the daemon accepts.
LD_LIBRARY_PATH=$dest/usr/lib "$dest/usr/bin/fovead" --check-config "$dest/etc/fovea/fovead.toml" -r /run/fovea \
  || fail "the default configuration does not pass --check-config"

# Each commented [[device]] example in it is valid once uncommented.
n=0
while IFS= read -r block; do
  printf '%b\n' "$block" > "$tmp/example.toml"
  LD_LIBRARY_PATH=$dest/usr/lib "$dest/usr/bin/fovead" --check-config "$tmp/example.toml" > /dev/null \
    || fail "commented example is not valid: $(cat "$tmp/example.toml")"
  n=$((n + 1))
done < <(awk '/^# \[\[device\]\]/ { if (b) print b; b = "[[device]]"; next }
              b && /^# [a-z_]+ = / { sub(/^# /, ""); b = b "\\n" $0; next }
              b { print b; b = "" }
              END { if (b) print b }' "$dest/etc/fovea/fovead.toml")
[ $n -ge 3 ] || fail "only $n commented device examples found"
echo "default configuration and its $n commented device examples: ok"

# The unit keeps the devices reachable: a closed device policy that allows
# exactly the classes the drivers open.
unit=$dest/usr/lib/systemd/system/fovead.service
grep -qx 'DevicePolicy=closed' "$unit" || fail "DevicePolicy"
for c in 'char-ttyS rw' 'char-ttyUSB rw' 'char-ttyACM rw' 'char-hidraw rw' 'char-usb_device rw' 'char-input r'; do
  grep -qx "DeviceAllow=$c" "$unit" || fail "no DeviceAllow=$c"
done
! grep -q '^PrivateDevices=yes' "$unit" || fail "PrivateDevices=yes hides the devices"
grep -qx 'CapabilityBoundingSet=' "$unit" || fail "capability bounding set not empty"
grep -q '^WatchdogSec=' "$unit" && grep -qx 'Type=notify' "$unit" || fail "watchdog"

# systemd-analyze verify: clean, with the man pages of Documentation= found in
# the tree. It checks ExecStart= against this host's /usr/bin, where fovead is
# not installed: that one complaint is accepted when the install tree holds
# the executable it names (--root= would need a whole system in the tree).
export MANPATH=$dest/usr/share/man
export XDG_RUNTIME_DIR=$tmp/xdg && mkdir -m 0700 "$XDG_RUNTIME_DIR"
verify() { # verify [--user] UNITFILE
  local out rest
  out=$(systemd-analyze "$@" 2>&1) || true
  rest=$(printf '%s\n' "$out" | grep -v "^fovead.service: Command /usr/bin/fovead is not executable" | grep -v '^$' || true)
  [ -z "$rest" ] || fail "systemd-analyze $*: $rest"
  if [ -n "$out" ]; then [ -x "$dest/usr/bin/fovead" ] || fail "no $dest/usr/bin/fovead"; fi
}
for u in fovead.service fovead.socket; do
  verify verify "$dest/usr/lib/systemd/system/$u"
  verify --user verify "$dest/usr/lib/systemd/user/$u"
done
echo "systemd-analyze verify: clean"

score=$(systemd-analyze security --offline=yes "$dest/usr/lib/systemd/system/fovead.service" 2>&1 \
        | sed -n 's/.*Overall exposure level for fovead.service: \([0-9.]*\).*/\1/p')
[ -n "$score" ] || fail "no exposure score"
awk -v s="$score" 'BEGIN { exit !(s <= 1.5) }' || fail "exposure $score > 1.5"
echo "exposure score $score <= 1.5: ok"

# sysusers and tmpfiles, applied by the real tools to a scratch root.
sysroot=$tmp/sysroot
mkdir -p "$sysroot/etc" "$sysroot/run"
systemd-sysusers --root="$sysroot" "$dest/usr/lib/sysusers.d/fovea.conf"
grep -q '^fovea:x:[0-9]*:[0-9]*:Fovea eye-tracking daemon:/nonexistent:/usr/sbin/nologin$' "$sysroot/etc/passwd" \
  || fail "sysusers: no user fovea"
grep -q '^fovea:x:' "$sysroot/etc/group" || fail "sysusers: no group fovea"
grep -q '^fovea-operator:x:' "$sysroot/etc/group" || fail "sysusers: no group fovea-operator"
uid=$(awk -F: '$1=="fovea"{print $3}' "$sysroot/etc/passwd")
[ "$uid" -lt 1000 ] || fail "fovea is not a system user (uid $uid)"
systemd-tmpfiles --root="$sysroot" --create "$dest/usr/lib/tmpfiles.d/fovea.conf"
[ "$(stat -c %a "$sysroot/run/fovea")" = 750 ] || fail "tmpfiles: /run/fovea mode"
echo "sysusers + tmpfiles: ok"

# The udev helper on report descriptors: an eye tracker's top-level usage page
# 0x12 in its 1- and 2-byte forms, a mouse's (0x01), none at all.
helper=$dest/usr/libexec/fovea/fovea-hid-usage-page
printf '\x05\x12\x09\x01\xa1\x01\xc0' > "$tmp/tracker.bin"
printf '\x06\x12\x00\x09\x01\xa1\x01\xc0' > "$tmp/tracker16.bin"
printf '\x05\x01\x09\x02\xa1\x01\xc0' > "$tmp/mouse.bin"
[ "$("$helper" "$tmp/tracker.bin")" = 0012 ] || fail "helper: tracker"
[ "$("$helper" "$tmp/tracker16.bin")" = 0012 ] || fail "helper: 2-byte usage page"
[ "$("$helper" "$tmp/mouse.bin")" = 0001 ] || fail "helper: mouse"
printf '\x09\x01' > "$tmp/none.bin"
! "$helper" "$tmp/none.bin" > /dev/null || fail "helper: no usage page must fail"
echo "udev helper: ok"

# Man pages render without warnings.
for m in "$dest"/usr/share/man/man*/*; do
  w=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -E UTF-8 -l -Tutf8 -Z "$m" 2>&1 >/dev/null)
  [ -z "$w" ] || fail "man page $m: $w"
done
echo "man pages: ok"

# Another prefix (make install PREFIX=/usr/local) reaches into the units.
DESTDIR=$tmp/local cmake --install "$build" --prefix /usr/local --component daemon > /dev/null
grep -q '^ExecStart=/usr/local/bin/fovead --config /usr/local/etc/fovea/fovead.toml ' \
  "$tmp/local/usr/local/lib/systemd/system/fovead.service" || fail "prefix /usr/local: ExecStart"
[ -e "$tmp/local/usr/local/etc/fovea/fovead.toml" ] || fail "prefix /usr/local: configuration"
echo "prefix /usr/local: ok"

#!/usr/bin/env bash
# The packages' dpkg -i round trip: user and groups created, runtime folder,
# conffile, units enabled, then purge. It changes the machine, so it runs only
# with FOVEA_TEST_DPKG=1 and is reported as skipped (77) otherwise, never as
# passed. Uses the .deb files service.packages built (builds them if absent).
set -euo pipefail
build=$1 src=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
if [ "${FOVEA_TEST_DPKG:-0}" != 1 ]; then
  echo "SKIP: dpkg -i round trip not run (set FOVEA_TEST_DPKG=1: it installs the packages on this machine)"
  exit 77
fi
out=$build/packages
v=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")-1
arch=$(dpkg --print-architecture)
[ -f "$out/fovea_${v}_$arch.deb" ] || "$src/packaging/make_debs.sh" "$build" "$src" > /dev/null
for p in fovea libfovea1 libfovea-dev; do [ -f "$out/${p}_${v}_$arch.deb" ] || fail "no $p package in $out"; done
[ -f "$out/python3-fovea_${v}_all.deb" ] || fail "no python3-fovea package in $out"
[ "$(id -u)" -eq 0 ] || fail "FOVEA_TEST_DPKG=1 needs root"
pkgs=(fovea libfovea1 libfovea-dev python3-fovea)
[ -f "$out/fovea-view_${v}_$arch.deb" ] && pkgs+=(fovea-view)
debs=(); for p in "${pkgs[@]}"; do debs+=("$out/${p}_${v}_"*.deb); done
trap 'dpkg --purge "${pkgs[@]}" > /dev/null 2>&1 || true' EXIT
apt-get install -y -q "${debs[@]}" > "$out/dpkg.log" 2>&1 || { cat "$out/dpkg.log"; fail "install"; }
getent passwd fovea > /dev/null || fail "no user fovea after install"
getent group fovea-operator > /dev/null || fail "no group fovea-operator after install"
[ "$(stat -c '%U:%G %a' /run/fovea)" = "fovea:fovea 750" ] || fail "/run/fovea: $(stat -c '%U:%G %a' /run/fovea)"
/usr/bin/fovead --check-config /etc/fovea/fovead.toml > /dev/null || fail "installed config"
/usr/bin/python3 -c 'import fovea' || fail "python3-fovea: Debian's python3 does not find it"
/usr/bin/fovea-plot --help > /dev/null || fail "python3-fovea: the installed fovea-plot does not run"
# postinst enabled the socket and the service (deb-systemd-helper, as dh_installsystemd does).
[ -L /etc/systemd/system/sockets.target.wants/fovead.socket ] || fail "fovead.socket not enabled"
[ -L /etc/systemd/system/multi-user.target.wants/fovead.service ] || fail "fovead.service not enabled"
dpkg --purge "${pkgs[@]}" > /dev/null
[ ! -e /etc/fovea/fovead.toml ] || fail "purge left the conffile"
[ ! -e /etc/systemd/system/sockets.target.wants/fovead.socket ] || fail "purge left fovead.socket enabled"
echo "dpkg -i round trip: ok"

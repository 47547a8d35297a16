#!/usr/bin/env bash
# Idempotent bootstrap: installs exactly the missing Debian 12 packages and
# creates build/venv for the Python side. Safe to run on every make target;
# it does nothing when everything is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

# C/C++ toolchain and libraries, from Debian 12 only (nothing vendored).
debs=(
  build-essential cmake ninja-build pkg-config git ccache
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  libglm-dev libgeographiclib-dev libmodbus-dev libhidapi-dev libusb-1.0-0-dev
  libglfw3-dev libegl-dev libgl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri libpng-dev
  xvfb xauth
  lintian fakeroot file
  python3 python3-venv
  mbpoll
)

missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bootstrap: installing missing Debian packages: ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Python side: one venv with the client package (editable) and the test tools.
venv=build/venv
req="clients/python/pyproject.toml scripts/bootstrap.sh"
stamp="$venv/.fovea-stamp"
want=$(cat $req | sha256sum | cut -d' ' -f1)
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  exit 0
fi
echo "bootstrap: creating $venv"
mkdir -p build
python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --upgrade pip
"$venv/bin/python" -m pip install -q pytest numpy pylsl matplotlib
# REMoDNaV (Dar, Wagner & Hanke 2021): a baseline row of `fovea bench events`; the bench skips it when absent.
"$venv/bin/python" -m pip install -q remodnav==1.1.1 || echo "bootstrap: remodnav not installed (the events bench will skip its baseline row)"
# Independent Modbus and CANopen stacks: the seat drivers' interop peers (docs/seat.md).
# pymodbus stays on 3.6: in 3.16 the datastore is mid-rewrite (the server context API answers DEVICE_BUSY).
"$venv/bin/python" -m pip install -q pymodbus==3.6.9 pyserial==3.5 python-can==4.6.1 canopen==2.4.1
"$venv/bin/python" -m pip install -q -e clients/python
echo "$want" > "$stamp"

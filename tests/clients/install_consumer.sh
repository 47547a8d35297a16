#!/usr/bin/env bash
# Installs Fovea into a scratch prefix and builds two consumers against it:
# one with find_package(Fovea), one with pkg-config. Runs both.
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d /tmp/fovea-install-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$src/tests/clients/consumer" -B "$tmp/b" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/cfg.log"
cmake --build "$tmp/b" > "$tmp/build.log"
export LD_LIBRARY_PATH="$tmp/prefix/lib"
"$tmp/b/consumer_c"
"$tmp/b/consumer_cpp"
"$tmp/b/consumer_cpp17"
libdir=$(ls -d "$tmp"/prefix/lib*/pkgconfig | head -1)
PKG_CONFIG_PATH=$libdir cc "$src/tests/clients/consumer/main.c" -o "$tmp/pc" $(PKG_CONFIG_PATH=$libdir pkg-config --cflags --libs fovea)
LD_LIBRARY_PATH=$(dirname "$libdir") "$tmp/pc"
# The SONAME carries the ABI version, as fovea.h states it (the one source).
abi=$(sed -n 's/^#define FOVEA_ABI_VERSION \([0-9]*\)$/\1/p' "$src/clients/c/include/fovea/fovea.h")
[ -n "$abi" ] || { echo "fovea.h states no FOVEA_ABI_VERSION" >&2; exit 1; }
objdump -p "$(dirname "$libdir")/libfovea.so" | grep -q "SONAME *libfovea.so.$abi\$" ||
  { echo "SONAME is not libfovea.so.$abi" >&2; exit 1; }
echo "consumer builds and runs: ok"

#!/usr/bin/env bash
# Installs Fovea into a scratch prefix and builds two consumers against it:
# one with find_package(Fovea), one with pkg-config. Runs both.
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d /tmp/fovea-install-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
# The consumers are built as the tree was: a sanitized libfovea (make test-asan)
# needs its runtime in the program too, as in any game that links it.
cached() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
cflags=$(cached CMAKE_C_FLAGS) cxxflags=$(cached CMAKE_CXX_FLAGS) ldflags=$(cached CMAKE_EXE_LINKER_FLAGS)
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$src/tests/clients/consumer" -B "$tmp/b" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  "-DCMAKE_C_FLAGS=$cflags" "-DCMAKE_CXX_FLAGS=$cxxflags" "-DCMAKE_EXE_LINKER_FLAGS=$ldflags" > "$tmp/cfg.log"
cmake --build "$tmp/b" > "$tmp/build.log"
export LD_LIBRARY_PATH="$tmp/prefix/lib"
"$tmp/b/consumer_c"
"$tmp/b/consumer_cpp"
"$tmp/b/consumer_cpp17"
libdir=$(ls -d "$tmp"/prefix/lib*/pkgconfig | head -1)
# shellcheck disable=SC2086 # the flags are words
PKG_CONFIG_PATH=$libdir cc $cflags "$src/tests/clients/consumer/main.c" -o "$tmp/pc" $ldflags \
  $(PKG_CONFIG_PATH=$libdir pkg-config --cflags --libs fovea)
LD_LIBRARY_PATH=$(dirname "$libdir") "$tmp/pc"
# The SONAME carries the ABI version, as fovea.h states it (the one source).
abi=$(sed -n 's/^#define FOVEA_ABI_VERSION \([0-9]*\)$/\1/p' "$src/clients/c/include/fovea/fovea.h")
[ -n "$abi" ] || { echo "fovea.h states no FOVEA_ABI_VERSION" >&2; exit 1; }
objdump -p "$(dirname "$libdir")/libfovea.so" | grep -q "SONAME *libfovea.so.$abi\$" ||
  { echo "SONAME is not libfovea.so.$abi" >&2; exit 1; }
echo "consumer builds and runs: ok"

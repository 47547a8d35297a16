#!/usr/bin/env bash
# `make bench` runs every benchmark (README): each fovea-bench-NAME program
# that CMake defines (the names are this script's arguments) appears as
# `fovea bench NAME` in the recipe `make -n bench` prints. Nothing is run.
set -euo pipefail
src=$1 build=$2
shift 2
[ $# -gt 0 ] || { echo "no fovea-bench-* target was passed: the CMake side found none"; exit 1; }
# The outer make's flags (jobserver, variables) are not this make's.
recipe=$(env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make --no-print-directory -n -C "$src" bench BUILD_DIR="$build")
missing=()
for name in "$@"; do
  grep -Eq "bin/fovea bench $name( |$)" <<< "$recipe" || missing+=("$name")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "make bench does not run: ${missing[*]}"
  echo "its recipe:"
  echo "$recipe"
  exit 1
fi
echo "make bench runs all $# benches: $*"

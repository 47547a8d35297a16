#!/usr/bin/env bash
# make package's .deb files: each one lintian passes without errors (the
# warnings left are explained in packaging/lintian.md), with the files and
# dependencies each package should carry. The dpkg -i round trip is its own
# test, packages_dpkg.sh (service.packages_dpkg).
set -euo pipefail
build=$1 src=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v lintian > /dev/null || { echo "SKIP: lintian not installed (scripts/bootstrap.sh installs it)"; exit 77; }
# A sanitized tree (make test-asan) is not what ships, and packaging runs no
# Fovea code; lintian over its bloated binaries took 8 minutes of the ASan run.
if grep -q '^CMAKE_CXX_FLAGS:[A-Z]*=.*-fsanitize' "$build/CMakeCache.txt"; then
  echo "SKIP: packages of a sanitized build are not checked (make test checks the real ones)"; exit 77
fi
"$src/packaging/make_debs.sh" "$build" "$src" > /dev/null
out=$build/packages
v=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")-1
arch=$(dpkg --print-architecture)
for p in fovea libfovea1 libfovea-dev; do [ -f "$out/${p}_${v}_$arch.deb" ] || fail "no $p package"; done
[ -f "$out/python3-fovea_${v}_all.deb" ] || fail "no python3-fovea package"
has() { dpkg-deb -c "$1" | grep -E " \./$2( -> .*)?\$" > /dev/null || fail "$(basename "$1") lacks $2"; }
has "$out/fovea_${v}_$arch.deb" usr/bin/fovead
has "$out/fovea_${v}_$arch.deb" usr/lib/systemd/system/fovead.socket
has "$out/fovea_${v}_$arch.deb" usr/lib/sysusers.d/fovea.conf
has "$out/fovea_${v}_$arch.deb" usr/share/man/man8/fovead.8.gz
has "$out/fovea_${v}_$arch.deb" etc/fovea/fovead.toml
has "$out/libfovea1_${v}_$arch.deb" usr/lib/libfovea.so.1
has "$out/libfovea-dev_${v}_$arch.deb" usr/lib/cmake/Fovea/FoveaConfig.cmake
has "$out/python3-fovea_${v}_all.deb" usr/lib/python3/dist-packages/fovea/client.py
# The Python package's console scripts (pyproject.toml [project.scripts]), which
# `fovea plot` / `fovea compare` run from beside fovea or PATH: executable
# launchers with man pages that run from the installed tree. Debian's python3
# has no numpy on this machine (python3-numpy, a dependency, is not installed
# here), so they run under the build's venv interpreter unless it has.
tmp=$(mktemp -d /tmp/fovea-packages-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
dpkg-deb -x "$out/python3-fovea_${v}_all.deb" "$tmp/py"
py=/usr/bin/python3; "$py" -c 'import numpy' 2> /dev/null || py=$build/venv/bin/python
for s in fovea-plot:scanpath2d fovea-compare:--grid; do
  tool=${s%%:*} word=${s#*:}
  has "$out/python3-fovea_${v}_all.deb" "usr/bin/$tool"
  has "$out/python3-fovea_${v}_all.deb" "usr/share/man/man1/$tool.1.gz"
  [ -x "$tmp/py/usr/bin/$tool" ] || fail "python3-fovea: $tool is not executable"
  [ "$(head -1 "$tmp/py/usr/bin/$tool")" = "#!/usr/bin/python3" ] || fail "python3-fovea: $tool does not start #!/usr/bin/python3"
  help=$(PYTHONPATH=$tmp/py/usr/lib/python3/dist-packages "$py" "$tmp/py/usr/bin/$tool" --help 2>&1) \
    || fail "python3-fovea: $tool --help failed: $help"
  printf '%s\n' "$help" | grep -q -- "$word" || fail "python3-fovea: $tool --help does not mention $word: $help"
done
dpkg-deb -f "$out/python3-fovea_${v}_all.deb" Recommends | grep -q python3-matplotlib || fail "python3-fovea must recommend matplotlib"
dpkg-deb -f "$out/fovea_${v}_$arch.deb" Depends | grep -q "libfovea1 (= $v)" || fail "fovea must depend on its libfovea1"
dpkg-deb -f "$out/fovea_${v}_$arch.deb" Depends | grep -q "libtomlplusplus3" || fail "shlibdeps did not run"
dpkg-deb --ctrl-tarfile "$out/fovea_${v}_$arch.deb" | tar -xO ./conffiles | grep -x /etc/fovea/fovead.toml > /dev/null \
  || fail "fovead.toml is not a conffile"
lint=$(lintian --tag-display-limit 0 "$out"/*.deb 2>&1 || true)
printf '%s\n' "$lint"
! printf '%s\n' "$lint" | grep -q '^E: ' || fail "lintian errors"
echo "packages built, lintian: no errors"

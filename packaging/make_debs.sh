#!/usr/bin/env bash
# make_debs.sh BUILD SRC: one .deb per install component, built with dpkg-deb
# from a DESTDIR install (no rebuild: debhelper would compile everything a
# second time). Policy by hand: stripped binaries, gzipped man pages and
# changelog, copyright, md5sums, conffiles, shlibs, dependencies from
# dpkg-shlibdeps. Output: BUILD/packages/*.deb
set -euo pipefail
build=$(realpath "$1") src=$(realpath "$2")
out=$build/packages
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
debver=$version-1
arch=$(dpkg --print-architecture)
maint="Fovea developers <fovea@lists.example.org>"
rm -rf "$out" && mkdir -p "$out/stage"

# pkg component architecture section "short description" "long description" extra-depends [recommends]
stage() {
  local pkg=$1 comp=$2 pkgarch=$3 section=$4 short=$5 long=$6 depends=$7 recommends=${8:-}
  local root=$out/stage/$pkg
  DESTDIR=$root cmake --install "$build" --prefix /usr --component "$comp" > /dev/null
  mkdir -p "$root/DEBIAN" "$root/usr/share/doc/$pkg"
  install -m 0644 "$src/packaging/debian/copyright" "$root/usr/share/doc/$pkg/copyright"
  printf '%s (%s) unstable; urgency=medium\n\n  * Built from the Fovea source tree by make package.\n\n -- %s  %s\n' \
    "$pkg" "$debver" "$maint" "$(date -R -u -d @"${SOURCE_DATE_EPOCH:-$(git -C "$src" log -1 --format=%ct 2>/dev/null || date +%s)}")" \
    | gzip -9n > "$root/usr/share/doc/$pkg/changelog.Debian.gz"
  # Docs the daemon package carries (service.md etc.) are already in its doc folder.
  if [ -d "$root/usr/share/doc/fovea" ] && [ "$pkg" != fovea ]; then rm -rf "$root/usr/share/doc/fovea"; fi
  find "$root/usr/share/man" -type f ! -name '*.gz' -exec gzip -9n {} + 2>/dev/null || true
  find "$root" -type f \( -perm -u+x -o -name '*.so*' \) -exec sh -c \
    'file -b "$1" | grep -q ELF && strip --remove-section=.comment --remove-section=.note --strip-unneeded "$1"' _ {} \;
  find "$root" -type d -exec chmod 0755 {} +
  find "$root" -path "$root/DEBIAN" -prune -o -type f ! -perm -u+x -exec chmod 0644 {} +
  local shdeps=""
  local elves
  elves=$(find "$root" -type f -exec sh -c 'file -b "$1" | grep -q ELF && echo "$1"' _ {} \;)
  if [ -n "$elves" ]; then
    # dpkg-shlibdeps wants a debian/control; libfovea.so.1 comes from our own libfovea1.
    local work=$out/shlibdeps-$pkg; mkdir -p "$work/debian"
    printf 'Source: fovea\n\nPackage: %s\nArchitecture: any\n' "$pkg" > "$work/debian/control"
    printf 'libfovea 1 libfovea1 (>= %s)\n' "$version" > "$work/debian/shlibs.local"
    shdeps=$(cd "$work" && dpkg-shlibdeps -O -l"$out/stage/libfovea1/usr/lib" $elves 2> "$out/shlibdeps-$pkg.log" | sed -n 's/^shlibs:Depends=//p')
    rm -rf "$work"
  fi
  local deps=$shdeps
  [ -n "$depends" ] && deps=${deps:+$deps, }$depends
  local size
  size=$(du -sk --exclude=DEBIAN "$root" | cut -f1)
  {
    echo "Package: $pkg"
    echo "Version: $debver"
    echo "Architecture: $pkgarch"
    echo "Maintainer: $maint"
    echo "Installed-Size: $size"
    [ -n "$deps" ] && echo "Depends: $deps"
    [ -n "$recommends" ] && echo "Recommends: $recommends"
    echo "Section: $section"
    echo "Priority: optional"
    echo "Homepage: https://github.com/fovea-project/fovea"
    echo "Description: $short"
    printf '%s\n' "$long" | fold -s -w 72 | sed 's/ *$//; s/^/ /'
  } > "$root/DEBIAN/control"
  (cd "$root" && find . -path ./DEBIAN -prune -o -type f -printf '%P\0' | sort -z | xargs -0 -r md5sum) > "$root/DEBIAN/md5sums"
  [ -s "$root/DEBIAN/md5sums" ] || rm "$root/DEBIAN/md5sums"
}

finish() { # pkg: build the .deb
  local root=$out/stage/$1
  chmod 0644 "$root"/DEBIAN/*
  for s in postinst prerm postrm; do [ -f "$root/DEBIAN/$s" ] && chmod 0755 "$root/DEBIAN/$s"; done
  fakeroot dpkg-deb --build -Zxz "$root" "$out" > /dev/null
}

long_common="Fovea is eye-tracking middleware for gaze-contingent VR labs: the daemon owns the eye and head trackers and streams raw and filtered gaze, vergence, head pose, events and metrics to any number of clients over shared memory and UDP."

# The library first: the others' dpkg-shlibdeps find libfovea.so.1 in its stage.
stage libfovea1 lib "$arch" libs "Fovea eye-tracking client library" \
  "$long_common This package holds libfovea, the C client library that reads the daemon's streams." ""
printf 'libfovea 1 libfovea1 (>= %s)\n' "$version" > "$out/stage/libfovea1/DEBIAN/shlibs"
echo "activate-noawait ldconfig" > "$out/stage/libfovea1/DEBIAN/triggers"
finish libfovea1

stage fovea daemon "$arch" science "eye-tracking middleware daemon" \
  "$long_common This package holds the daemon fovead (a hardened system service, socket-activated), the fovea command line client, the device emulators and the udev rules." \
  "libfovea1 (= $debver), systemd, init-system-helpers (>= 1.54~)"
install -m 0755 "$src/packaging/debian/fovea.postinst" "$out/stage/fovea/DEBIAN/postinst"
install -m 0755 "$src/packaging/debian/fovea.prerm" "$out/stage/fovea/DEBIAN/prerm"
install -m 0755 "$src/packaging/debian/fovea.postrm" "$out/stage/fovea/DEBIAN/postrm"
echo /etc/fovea/fovead.toml > "$out/stage/fovea/DEBIAN/conffiles"
finish fovea

stage libfovea-dev dev "$arch" libdevel "Fovea eye-tracking client library (development files)" \
  "$long_common This package holds the C and C++ headers, the pkg-config file and the CMake package (find_package(Fovea))." \
  "libfovea1 (= $debver)"
finish libfovea-dev

stage python3-fovea python all python "Fovea eye-tracking client for Python 3" \
  "$long_common This package holds the pure-Python client (import fovea): shared memory readers, UDP subscriber and control socket; and fovea-plot and fovea-compare, the scanpath figures and comparison that fovea plot and fovea compare run (they read recordings with pyxdf, from PyPI)." \
  "python3, python3-numpy" "python3-matplotlib"
finish python3-fovea

if [ -x "$build/bin/fovea-view" ]; then
  stage fovea-view renderer "$arch" science "gaze-contingent reference renderer for Fovea" \
    "$long_common This package holds fovea-view, an OpenGL renderer with gaze-contingent depth of field and terrain level of detail." ""
  finish fovea-view
fi
rm -rf "$out/stage"
ls "$out"/*.deb

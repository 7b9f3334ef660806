#!/usr/bin/env bash
# Builds the DEBs and checks them the way a user gets them: the contents (desktop file, AppStream
# metainfo, icon, man pages, both validators), then a clean Debian 12 chroot (debootstrap
# --variant=minbase) where `apt install ./fringe-studio_*.deb` must pull every runtime dependency
# and the installed programs must run (a headless scan to scan.ply, the studio's --help).
# Usage: scripts/deb-check.sh [CHROOT_DIR]   (default build/deb-chroot; needs root and the archive)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
chroot_dir=${1:-$FRINGE_BUILD/deb-chroot}
fringe_build >/dev/null
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
for p in debootstrap desktop-file-utils appstream; do
  dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -q installed ||
    { $sudo apt-get update -qq; $sudo apt-get install -y -qq --no-install-recommends "$p" >/dev/null; }
done
(cd "$FRINGE_BUILD" && rm -f ./*.deb && cpack -G DEB >/dev/null)
deb=$(ls "$FRINGE_BUILD"/fringe-studio_*.deb)
dev=$(ls "$FRINGE_BUILD"/libfringe-dev_*.deb)
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in usr/bin/fringe usr/bin/fringe-studio usr/share/applications/org.fringestudio.FringeStudio.desktop \
         usr/share/metainfo/org.fringestudio.FringeStudio.metainfo.xml \
         usr/share/icons/hicolor/scalable/apps/org.fringestudio.FringeStudio.svg \
         usr/share/man/man1/fringe.1 usr/share/man/man1/fringe-studio.1; do
  grep -qx "./$f" <<<"$contents" || { echo "deb-check: $deb lacks /$f"; exit 1; }
done
dev_contents=$(dpkg-deb -c "$dev")
grep -q 'include/fringe/core/pipeline/scan.h' <<<"$dev_contents" || { echo "deb-check: $dev lacks the headers"; exit 1; }
grep -q 'cmake/FringeStudio/FringeStudioConfig.cmake' <<<"$dev_contents" || { echo "deb-check: $dev lacks the CMake package"; exit 1; }
work=$(mktemp -d)
dpkg-deb -x "$deb" "$work"
desktop-file-validate "$work/usr/share/applications/org.fringestudio.FringeStudio.desktop"
appstreamcli validate --no-net "$work/usr/share/metainfo/org.fringestudio.FringeStudio.metainfo.xml" >/dev/null
rm -rf "$work"
echo "deb-check: contents and validators ok ($(basename "$deb"), $(basename "$dev"))"

# A clean system: only Debian's minimal base, then the package with what it depends on.
if [[ ! -x $chroot_dir/usr/bin/apt-get ]]; then
  $sudo rm -rf "$chroot_dir"
  $sudo debootstrap --variant=minbase bookworm "$chroot_dir" http://deb.debian.org/debian >/dev/null
fi
$sudo cp "$deb" "$chroot_dir/tmp/"
$sudo cp /etc/resolv.conf "$chroot_dir/etc/resolv.conf" 2>/dev/null || true
$sudo chroot "$chroot_dir" sh -c "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq /tmp/$(basename "$deb") >/dev/null"
$sudo chroot "$chroot_dir" sh -ec 'cd /tmp; fringe --version; fringe scan --out scan.ply --json >scan.json; tail -1 scan.json
  test -s scan.ply; fringe-studio --help | head -1; ls /usr/share/man/man1/fringe.1* /usr/share/man/man1/fringe-studio.1*'
echo "deb-check: installed and ran in a clean Debian 12 chroot ($chroot_dir)"

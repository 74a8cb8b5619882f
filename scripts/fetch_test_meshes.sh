#!/usr/bin/env bash
# Fetches CGAL's demo meshes (the Stanford bunny and others, Debian package
# libcgal-demo, 24 MB; downloaded, not installed) into build/test-meshes/, where
# the optional tests look for them (or set MICROSCATTER_TEST_MESHES to
# build/test-meshes/data/meshes).
#
#   scripts/fetch_test_meshes.sh
set -euo pipefail
source "$(dirname "$0")/common.sh"
case "${1:-}" in -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
dest="${MICROSCATTER_ROOT}/build/test-meshes"
if [ -f "$dest/data/meshes/bunny00.off" ]; then log "already there: $dest/data/meshes"; exit 0; fi
mkdir -p "$dest"
cd "$dest"
apt-get download libcgal-demo >/dev/null || die "apt-get download libcgal-demo failed"
dpkg -x libcgal-demo_*.deb x
tar -xzf x/usr/share/doc/libcgal-dev/data.tar.gz data/meshes
rm -rf x libcgal-demo_*.deb
log "meshes in $dest/data/meshes"

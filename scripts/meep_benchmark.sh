#!/usr/bin/env bash
# The wave-optics first bounce against a rigorous solver: installs Meep
# (Debian's python3-meep, scripts/packages-meep.txt), builds bsdfgen (Release)
# and runs tests/bench/meep_grating.py, which writes
# docs/benchmarks/meep_grating.dat and prints the L1 differences per case.
#
#   scripts/meep_benchmark.sh [--resolution N] [--quick] [--convergence 40,80,120]
#
# Takes a few minutes at the default 80 pixels per µm (--quick: under a minute).
set -euo pipefail
source "$(dirname "$0")/common.sh"

case "${1:-}" in
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac
ensure_packages
ensure_packages "${MICROSCATTER_ROOT}/scripts/packages-meep.txt"
release="${MICROSCATTER_ROOT}/build/release"
mkdir -p "${MICROSCATTER_ROOT}/build"
configure_build "$release" -DCMAKE_BUILD_TYPE=Release
build "$release" bsdfgen_app
log "running the Meep comparison"
# Debian's interpreter: python3-meep installs for it, not for others on PATH.
/usr/bin/python3 "${MICROSCATTER_ROOT}/tests/bench/meep_grating.py" \
    --bsdfgen "$release/bin/bsdfgen" --out "${MICROSCATTER_ROOT}/docs/benchmarks/meep_grating.dat" "$@"

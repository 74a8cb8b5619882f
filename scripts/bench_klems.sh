#!/usr/bin/env bash
# Radiance's sawtooth test through bsdfgen: the profile of Radiance's
# test/renders/sawtooth.pts (rising over 2 units at 26.57°, falling over 1 at
# 45°, period 3), a specular reflector of 0.7, a Klems Full BSDF written by
# `bsdfgen run --incident-basis klems-full --export radiance-klems:...`.
# Prints the median wall time of N runs per sample count and what Radiance's
# loader would see; with --reference FILE (a Klems Full XML of the same
# surface, e.g. genBSDF's result Radiance keeps as test/renders/sawtooth.xml)
# also the per-patch hemispherical reflectance against it.
#
#   scripts/bench_klems.sh [--repetitions N] [--reference FILE]
set -euo pipefail
source "$(dirname "$0")/common.sh"

reps=3
reference=""
while [ $# -gt 0 ]; do
    case "$1" in
        --repetitions) reps="$2"; shift 2 ;;
        --reference) reference="$2"; shift 2 ;;
        -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) die "unknown argument '$1' (allowed: --repetitions N, --reference FILE, --help)" ;;
    esac
done
[[ "$reps" =~ ^[1-9][0-9]*$ ]] || die "--repetitions must be a positive integer, got '$reps'"
[ -z "$reference" ] || [ -r "$reference" ] || die "cannot read --reference '$reference'"

ensure_packages
release="${MICROSCATTER_ROOT}/build/release"
mkdir -p "${MICROSCATTER_ROOT}/build"
[ -f "$release/CMakeCache.txt" ] || configure_build "$release" -DCMAKE_BUILD_TYPE=Release
build "$release" bsdfgen_app microgeom_app
bin="$release/bin"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Our ridges rise toward -x; Radiance's profile rises toward +x: the same
# surface mirrored in x (compared with --mirror-x below).
"$bin/microgeom" generate ridged --theta-r 26.5651 --back-wall 45 --pitch 3 --axis y \
    --size 30x30 -o "$work/saw.ply" 2>/dev/null
for samples in 1e4 1e5; do
    times=()
    for ((r = 0; r < reps; ++r)); do
        start=$(date +%s.%N)
        "$bin/bsdfgen" run --geometry "$work/saw.ply" --material mirror:0.7 --mode GM \
            --incident-basis klems-full --samples "$samples" --quiet -o "$work/saw.bsdf" \
            --export "radiance-klems:$work/saw_$samples.xml" >/dev/null 2>&1
        times+=("$(echo "$(date +%s.%N) - $start" | bc -l)")
    done
    median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
    printf 'samples %s per slice, 145 slices: median %.1f s of %d runs (%s)\n' "$samples" "$median" \
        "$reps" "$(printf '%.1f ' "${times[@]}")"
    "$bin/bsdfgen" info "$work/saw_$samples.xml" | sed 's/^/  /'
    if [ -n "$reference" ]; then
        python3 "${MICROSCATTER_ROOT}/tests/bench/klems_sawtooth.py" "$work/saw_$samples.xml" \
            "$reference" --mirror-x | sed 's/^/  /'
    fi
done

#!/usr/bin/env bash
# bsdfgen at full scale (docs/benchmarks.md, "bsdfgen: large runs"):
#  1. strong scaling on this machine: the same 16-direction GM run as one
#     process (all threads, and one thread) and across 2 MPI ranks (all
#     threads each, and one thread each), medians of N pairs (farm-bench);
#  2. the thesis-sized table: 75 x 300 incident directions x 8 wavelengths at
#     128^2 bins, a GS run of flat glass (cheap per slice, so the figures are
#     the file's and the bookkeeping's): wall time, peak memory, size on disk,
#     then the time to open it (TabulatedBsdf::Open through `bsdfgen info`,
#     which reads every direction's headers), to draw one slice (`bsdfgen
#     slice`, which reads the manifest and that slice's file only) and to
#     resume a finished run (nothing left: the missing-direction scan).
#
#   scripts/bench_large.sh [--repetitions N] [--grid NTHETAxNPHI] [--skip-scaling]
set -euo pipefail
source "$(dirname "$0")/common.sh"

reps=3
grid=75x300
scaling=1
while [ $# -gt 0 ]; do
    case "$1" in
        --repetitions) reps="$2"; shift 2 ;;
        --grid) grid="$2"; shift 2 ;;
        --skip-scaling) scaling=0; shift ;;
        -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) die "unknown argument '$1' (allowed: --repetitions N, --grid TxP, --skip-scaling)" ;;
    esac
done
[[ "$reps" =~ ^[1-9][0-9]*$ ]] || die "--repetitions must be a positive integer, got '$reps'"
ensure_packages
release="${MICROSCATTER_ROOT}/build/release"
bsdfgen="$release/bin/bsdfgen"
[ -x "$bsdfgen" ] || die "build first (scripts/test.sh or cmake --build $release)"
command -v farm-bench >/dev/null || die "farm-bench (the workplace's timer) is not on PATH"
work="${MICROSCATTER_ROOT}/build/bench_large"
rm -rf "$work" && mkdir -p "$work"
mpirun=(mpirun --allow-run-as-root --oversubscribe)

if [ "$scaling" -eq 1 ]; then
    run="run --generate hemispheres --material dielectric:1.5 --mode GM --res 128 --samples 4e6 \
--theta-i 0,5,10,15,20,25,30,35,40,45,50,55,60,65,70,75 --quiet"
    timeout=$((reps * 200 + 200))
    log "scaling: 2 ranks x all threads against one process"
    farm-bench -n "$reps" --timeout "$timeout" --vs "$bsdfgen $run -o $work/b.bsdf" -- \
        "${mpirun[@]}" -np 2 "$bsdfgen" $run -o "$work/a.bsdf"
    log "scaling: 2 ranks x 1 thread against one process x 2 threads (MPI against threads)"
    farm-bench -n "$reps" --timeout "$timeout" --vs "$bsdfgen $run --threads 2 -o $work/b.bsdf" -- \
        "${mpirun[@]}" -np 2 "$bsdfgen" $run --threads 1 -o "$work/a.bsdf"
    log "scaling: one thread against two"
    farm-bench -n "$reps" --timeout "$timeout" --vs "$bsdfgen $run --threads 2 -o $work/b.bsdf" -- \
        "$bsdfgen" $run --threads 1 -o "$work/a.bsdf"
fi

log "the thesis-sized table: --incident-grid $grid, 8 wavelengths, 128^2 bins, GS flat glass"
table="$work/thesis.bsdf"
/usr/bin/time -f "run: %e s wall, %M KiB peak" "$bsdfgen" run --generate flat \
    --material dielectric:1.5 --mode GS --incident-grid "$grid" --wavelengths 8 --res 128 \
    --samples 1e4 --quiet -o "$table" > "$work/run.txt" 2> "$work/run.err" ||
    { cat "$work/run.err" >&2; die "the thesis-sized run failed"; }
grep -E "^run:|wrote" "$work/run.err"
echo "on disk: $(du -sh "$table" | cut -f1), $(find "$table/incident" -name '*.exr' | wc -l) files"
/usr/bin/time -f "open (bsdfgen info, every header): %e s wall, %M KiB peak" \
    "$bsdfgen" info "$table" > /dev/null
/usr/bin/time -f "one slice (bsdfgen slice, manifest + one file): %e s wall, %M KiB peak" \
    "$bsdfgen" slice "$table" --theta-i 45 --phi-i 90 -o "$work/slice.png" 2>&1 | grep -v wrote
cp -r "$table" "$work/again.bsdf.partial"
/usr/bin/time -f "resume with nothing left: %e s wall" "$bsdfgen" run --generate flat \
    --material dielectric:1.5 --mode GS --incident-grid "$grid" --wavelengths 8 --res 128 \
    --samples 1e4 --quiet --resume -o "$work/again.bsdf" 2>&1 >/dev/null | grep -E "wall|resume:"

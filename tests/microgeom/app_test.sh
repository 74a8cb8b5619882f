#!/usr/bin/env bash
# The microgeom tool end to end, where the tool itself decides what to say:
# what `info` reports about tiling (yes / no / unknown), and the warning of
# `subdivide --loop` on a periodic tile. Which formats record the tiling is
# io_test's business (ReadReport::tiling_recorded).
# app_test.sh MICROGEOM WORK_DIR
set -euo pipefail
tool="$1"; work="$2"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "app_test: FAIL: $*" >&2; exit 1; }
# tileable FILE: the value of the "tileable" line of `info FILE`.
tileable() { "$tool" info "$1" 2>/dev/null | sed -n 's/^  tileable  *//p'; }
json_tileable() { "$tool" info --json "$1" 2>/dev/null | sed -n 's/^ *"tileable": \(.*\),$/\1/p'; }

"$tool" generate sinusoid --size 20x20 --resolution 1 -o "$work/tile.ply" 2>/dev/null
[[ "$(tileable "$work/tile.ply")" == "yes" ]] || fail "tile.ply: '$(tileable "$work/tile.ply")'"

# Loop subdivision of a periodic tile: a warning, and the output says "no".
"$tool" subdivide "$work/tile.ply" --loop 1 -o "$work/loop.ply" 2>"$work/loop.err"
grep -q "warning: .*tile.ply is a periodic tile, but Loop subdivision moves its border" \
    "$work/loop.err" || fail "no warning: $(cat "$work/loop.err")"
grep -q "not tileable" "$work/loop.err" || fail "output not reported as not tileable"
[[ "$(tileable "$work/loop.ply")" == "no" ]] || fail "loop.ply: '$(tileable "$work/loop.ply")'"
[[ "$(json_tileable "$work/loop.ply")" == "false" ]] || fail "loop.ply --json"

# No warning where nothing periodic is lost: an open patch, or --max-edge.
"$tool" subdivide "$work/loop.ply" --loop 1 -o "$work/loop2.ply" 2>"$work/loop2.err"
! grep -q warning "$work/loop2.err" || fail "warning for an open patch: $(cat "$work/loop2.err")"
"$tool" subdivide "$work/tile.ply" --max-edge 0.5 -o "$work/split.ply" 2>"$work/split.err"
! grep -q warning "$work/split.err" || fail "warning for --max-edge: $(cat "$work/split.err")"
[[ "$(tileable "$work/split.ply")" == "yes" ]] || fail "split.ply: '$(tileable "$work/split.ply")'"

# STL records no tiling: unknown, null in JSON.
"$tool" subdivide "$work/tile.ply" --max-edge 2 -o "$work/tile.stl" 2>/dev/null
[[ "$(tileable "$work/tile.stl")" == "unknown (the file does not record it)" ]] ||
    fail "tile.stl: '$(tileable "$work/tile.stl")'"
[[ "$(json_tileable "$work/tile.stl")" == "null" ]] || fail "tile.stl --json"
# A grating: tileable, its source in the log; --blaze and --depth exclude each other.
"$tool" generate grating --profile binary --period 4 --depth 0.125 --duty 0.25 --size 12x4 \
    -o "$work/grating.ply" 2>"$work/grating.err"
grep -q "grating(profile=binary, period=4um, depth=0.125um, duty=0.25" "$work/grating.err" ||
    fail "grating: $(cat "$work/grating.err")"
[[ "$(tileable "$work/grating.ply")" == "yes" ]] || fail "grating.ply: '$(tileable "$work/grating.ply")'"
"$tool" generate grating --help | grep -q -- "--chords.*24" || fail "grating --help lacks defaults"
set +e
"$tool" generate grating --profile blazed --blaze 10 --depth 1 -o "$work/blazed.ply" 2>"$work/blazed.err"
rc=$?
"$tool" generate grating --profile square -o "$work/square.ply" 2>"$work/square.err"
rc_square=$?
set -e
[[ $rc -ne 0 ]] && grep -q "excludes" "$work/blazed.err" || fail "--blaze with --depth: $(cat "$work/blazed.err")"
[[ $rc_square -eq 1 ]] && grep -q "profile 'square' is unknown" "$work/square.err" ||
    fail "--profile square: $(cat "$work/square.err")"
echo "app_test: ok"

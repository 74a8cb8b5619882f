#!/usr/bin/env bash
# The bsdfgen tool end to end: a run writes a BSDF file that info and slice
# read back; bad input is refused with exit code 1 (invalid input) before any
# work, naming what was wrong, and leaves an existing output untouched.
# bsdfgen_test.sh BSDFGEN WORK_DIR
set -euo pipefail
tool="$1"; work="$2"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "bsdfgen_test: FAIL: $*" >&2; exit 1; }

"$tool" run --generate flat --material mirror:0.5 --theta-i 0,45 --res 16 --samples 4096 \
    --quiet -o "$work/flat.bsdf" --pictures "$work/pictures" >"$work/run.txt" 2>"$work/run.err" ||
    fail "run: $(cat "$work/run.err")"
[ -s "$work/flat.bsdf" ] || fail "no BSDF file"
ls "$work/pictures"/flat_theta45.00_phi000.00_log2.png >/dev/null || fail "no pictures"
"$tool" info "$work/flat.bsdf" >"$work/info.txt" || fail "info"
grep -q "mirror" "$work/info.txt" || fail "info does not name the material"
"$tool" info --json "$work/flat.bsdf" >"$work/info.json"
grep -q '"reflected_direct": 0.5' "$work/info.json" || fail "flat mirror 0.5 not reflected: $(grep reflected_direct "$work/info.json")"
"$tool" slice "$work/flat.bsdf" --theta-i 40 --log -o "$work/slice.png" 2>"$work/slice.err"
grep -q "theta_i = 45" "$work/slice.err" || fail "slice did not pick the nearest direction: $(cat "$work/slice.err")"
[ -s "$work/slice.png" ] || fail "no slice picture"

# Wave optics: a flat mirror under a 2 um window reflects its R = 0.5 (the
# facet integral), and the log names the model and the integrator.
"$tool" run --generate flat:size=8x8 --material mirror:0.5 --mode WS --coherence 1um \
    --wavelengths 400:600:2 --res 24 --quiet -o "$work/ws.bsdf" >/dev/null 2>"$work/ws.err" ||
    fail "WS run: $(cat "$work/ws.err")"
grep -q "Kirchhoff" "$work/ws.err" || fail "WS log does not name the model: $(cat "$work/ws.err")"
"$tool" info --json "$work/ws.bsdf" >"$work/ws.json"
"$tool" info "$work/ws.bsdf" | grep -q "wave optics: measured:" ||
    fail "info does not record the integrator's measured cost"
grep -q '"wavelength_nm": 450' "$work/ws.json" || fail "400:600:2 did not give 450 and 550 nm"
grep -q '"reflected_direct": 0.50' "$work/ws.json" ||
    grep -q '"reflected_direct": 0.49' "$work/ws.json" ||
    fail "WS flat mirror: $(grep reflected_direct "$work/ws.json")"
"$tool" slice "$work/ws.bsdf" --theta-i 0 -o "$work/ws.csv" 2>/dev/null || fail "slice to CSV"
head -2 "$work/ws.csv" | tail -1 | grep -q "^hemisphere,i,j,x,y,z,theta_o_deg,phi_o_deg,inside,f_450nm" ||
    fail "CSV header: $(head -2 "$work/ws.csv")"
[ "$(wc -l <"$work/ws.csv")" -eq $((2 + 2 * 24 * 24)) ] || fail "CSV rows: $(wc -l <"$work/ws.csv")"
"$tool" slice "$work/ws.bsdf" --theta-i 0 --wavelength 560 -o "$work/ws.exr" 2>"$work/exr.err" ||
    fail "slice to EXR: $(cat "$work/exr.err")"
grep -q "wavelength 550 nm" "$work/exr.err" || fail "EXR did not pick 550 nm: $(cat "$work/exr.err")"
[ -s "$work/ws.exr" ] || fail "no EXR"
# The coherent part: all of a flat mirror's light (info's column, the CSV's
# and the slice term); a geometric-optics file has none, and says so.
grep -q '"coherent_reflected": 0.49' "$work/ws.json" || grep -q '"coherent_reflected": 0.5' "$work/ws.json" ||
    fail "WS flat mirror coherent part: $(grep coherent_reflected "$work/ws.json")"
"$tool" info "$work/ws.bsdf" | grep -q "f_lost" || fail "info lacks the f_lost column"
head -2 "$work/ws.csv" | tail -1 | grep -q "coherent_450nm" || fail "CSV lacks the coherent column"
"$tool" slice "$work/ws.bsdf" --term coherent --log -o "$work/coherent.png" 2>/dev/null ||
    fail "slice --term coherent"
set +e
"$tool" slice "$work/flat.bsdf" --term coherent -o "$work/none.png" 2>"$work/term.err"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "--term coherent of a GS file gave exit code $rc"
grep -q "wave-optics modes" "$work/term.err" || fail "--term coherent message: $(cat "$work/term.err")"
[ ! -e "$work/none.png" ] || fail "--term coherent of a GS file wrote a picture"

# Export: a Klems run writes its Radiance XML in one go; export and info read
# it back; what a format cannot hold is refused before anything is written.
"$tool" run --generate flat --material mirror:0.5 --incident-basis klems-quarter --res 16 \
    --samples 1024 --quiet -o "$work/klems.bsdf" --export "radiance-klems:$work/klems.xml" \
    >/dev/null 2>"$work/klems.err" || fail "run --export: $(cat "$work/klems.err")"
"$tool" info "$work/klems.xml" >"$work/klems.txt" || fail "info on the XML"
grep -q "LBNL/Klems Quarter" "$work/klems.txt" || fail "info XML: $(cat "$work/klems.txt")"
grep -q "Reflection Back .*mean 0.5000" "$work/klems.txt" || fail "info XML energy: $(cat "$work/klems.txt")"
"$tool" export "$work/klems.bsdf" --format radiance-klems --basis quarter -o "$work/again.xml" \
    2>/dev/null || fail "export"
cmp -s <(grep -v "^<!--" "$work/klems.xml") <(grep -v "^<!--" "$work/again.xml") ||
    fail "run --export and export differ"
# RGL (Mitsuba 3, pbrt-v4): from a table at one azimuth; info reads it back.
"$tool" run --generate hemispheres:size=10x10 --material conductor:gold --mode GM --res 16 \
    --theta-i 0,20,40,60,80 --samples 1024 --quiet -o "$work/iso.bsdf" \
    --export "rgl:$work/iso_rgl.bsdf" >/dev/null 2>"$work/rgl.err" || fail "rgl: $(cat "$work/rgl.err")"
"$tool" info "$work/iso_rgl.bsdf" >"$work/rgl.txt" || fail "info on the RGL file"
grep -q "isotropic: yes" "$work/rgl.txt" || fail "info RGL: $(cat "$work/rgl.txt")"
grep -q "spectra  *float32  *\[1, 5, 8, 32, 32\]" "$work/rgl.txt" || fail "RGL fields: $(cat "$work/rgl.txt")"
"$tool" export "$work/iso.bsdf" --format radiance-ttree --tree-resolution 5 -o "$work/iso_tt.xml" \
    2>"$work/tt.err" || fail "ttree: $(cat "$work/tt.err")"
"$tool" info "$work/iso_tt.xml" | grep -q "TensorTree3" || fail "info on the tensor tree"
set +e
"$tool" export "$work/flat.bsdf" --format radiance-klems -o "$work/no.xml" 2>"$work/exp.err"
rc=$?
"$tool" export "$work/klems.bsdf" --format merl -o "$work/no.binary" 2>>"$work/exp.err"
rc2=$?
"$tool" info "$work/run.txt" >/dev/null 2>>"$work/exp.err"
rc3=$?
set -e
[ "$rc" -eq 1 ] && [ "$rc2" -eq 1 ] && [ "$rc3" -eq 1 ] || fail "export refusals: $rc $rc2 $rc3"
grep -q "incident-basis klems-full" "$work/exp.err" || fail "Klems refusal: $(cat "$work/exp.err")"
grep -q "isotropic reflection only" "$work/exp.err" || fail "MERL refusal: $(cat "$work/exp.err")"
[ ! -e "$work/no.xml" ] && [ ! -e "$work/no.binary" ] || fail "a refused export wrote a file"

# Bad input: exit 1, a message naming the problem, the old output untouched.
cp "$work/flat.bsdf" "$work/keep.bsdf"
expect_invalid() {
    local needle="$1"; shift
    set +e
    "$tool" run --samples 4096 --quiet -o "$work/keep.bsdf" "$@" \
        >/dev/null 2>"$work/bad.err"
    local rc=$?
    set -e
    [ "$rc" -eq 1 ] || fail "$* gave exit code $rc, expected 1: $(cat "$work/bad.err")"
    grep -qi -- "$needle" "$work/bad.err" || fail "$*: message lacks '$needle': $(cat "$work/bad.err")"
    cmp -s "$work/flat.bsdf" "$work/keep.bsdf" || fail "$* touched the existing output"
}
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n' >"$work/square.obj"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 4 3\n' >"$work/flipped.obj"
expect_invalid "theta 90" --generate flat --theta-i 90
expect_invalid "--res 0" --generate flat --res 0
expect_invalid "must be > 0" --generate flat --material dielectric:0
expect_invalid "unknown material" --generate flat --material glass:1.5
expect_invalid "--coherence" --generate flat --mode WM --coherence lots
expect_invalid "FROM:TO:N" --generate flat --mode WS --wavelengths 400:700
expect_invalid "unknown parameter 'radius'" --generate flat:radius=2
expect_invalid "give depth or blaze, not both" --generate grating:profile=blazed,depth=0.1,blaze=10
expect_invalid "profile 'square' is unknown" --generate grating:profile=square
expect_invalid "chords = 2.5 is not a whole number" --generate grating:chords=2.5
expect_invalid "duty = 1.5 is out of range" --generate grating:profile=binary,duty=1.5
expect_invalid "no integrator is predicted" --generate hemispheres --mode WM --res 16 \
    --wavelengths 555 --time-budget 0.000001
expect_invalid "--integrator orders needs a periodic tile" --generate hemispheres --mode WS \
    --res 16 --wavelengths 555 --boundary open --integrator orders
expect_invalid "isotropic reflection only" --generate flat --incident-basis klems-quarter \
    --export "merl:$work/x.binary"
expect_invalid "a Klems matrix needs every patch" --generate flat --theta-i 0,30 \
    --export "radiance-klems:$work/x.xml"
expect_invalid "expected FORMAT:PATH" --generate flat --export "$work/x.xml"
expect_invalid "does not tile" --geometry "$work/square.obj" --boundary periodic
expect_invalid "orientation" --geometry "$work/flipped.obj"
# An output that cannot be written is reported (exit 3) before any tracing.
set +e
"$tool" run --generate flat --samples 4096 --quiet -o "$work/missing/x.bsdf" >/dev/null 2>"$work/io.err"
rc=$?
set -e
[ "$rc" -eq 3 ] || fail "unwritable output gave exit code $rc, expected 3: $(cat "$work/io.err")"
grep -q "missing" "$work/io.err" || fail "the message does not name the folder: $(cat "$work/io.err")"
! grep -q "backend:" "$work/io.err" || fail "work started before the output was checked"
echo "bsdfgen_test: ok"

#!/usr/bin/env bash
# The brdf tool end to end: eval writes a picture, a CSV and a BSDF file in
# bsdfgen's layout that compare and bsdfgen-format readers take back; contrast
# reports C3's findings and C4's orientation contrast; render writes the
# checkerboard and C4's smileys; bad input is refused
# with exit code 1 before any work, naming what was wrong, and leaves an
# existing output untouched.
# brdf_app_test.sh BRDF WORK_DIR
set -euo pipefail
tool="$1"; work="$2"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "brdf_app_test: FAIL: $*" >&2; exit 1; }

"$tool" --help >"$work/help.txt"
grep -q "Exit codes" "$work/help.txt" || fail "--help lacks the exit codes"
"$tool" eval --help | grep -q "default\|=128\|128" || fail "eval --help does not show defaults"

# eval: all three outputs; the CSV and the BSDF file hold the same bins.
"$tool" eval --model ridged --theta-r 10 --alpha-u 0.1 --alpha-v 0.1 --ior 1.5 --rho-d 0.2 \
    --theta-i 30 --phi-i 0 --res 24 -o "$work/slice.png" --csv "$work/slice.csv" \
    --exr "$work/slice.bsdf" --json >"$work/eval.json" 2>"$work/eval.err" ||
    fail "eval: $(cat "$work/eval.err")"
[ -s "$work/slice.png" ] || fail "no picture"
[ "$(sed -n 2p "$work/slice.csv")" = "bin,i,j,x,y,z,theta_o_deg,phi_o_deg,inside,f_per_sr" ] ||
    fail "CSV header: $(sed -n 2p "$work/slice.csv")"
[ "$(wc -l <"$work/slice.csv")" -eq $((24 * 24 + 2)) ] || fail "CSV rows: $(wc -l <"$work/slice.csv")"
grep -q '"albedo"' "$work/eval.json" || fail "eval --json lacks the albedo"
"$tool" compare "$work/slice.csv" "$work/slice.bsdf" --json >"$work/same.json"
python3 - "$work/same.json" <<'PY' || fail "CSV and BSDF file differ: $(cat "$work/same.json")"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["relative_l1"] < 1e-6 and d["peak_shift_deg"] == 0.0, d
PY
# A different slice: compare sees the difference and the shifted peak.
"$tool" eval --theta-r 10 --theta-i 50 --phi-i 0 --res 24 --csv "$work/other.csv" 2>/dev/null >/dev/null
"$tool" compare "$work/other.csv" "$work/slice.csv" --json >"$work/diff.json"
python3 - "$work/diff.json" <<'PY' || fail "compare: $(cat "$work/diff.json")"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["relative_l1"] > 0.2 and d["peak_shift_deg"] > 5.0, d
PY
"$tool" compare "$work/other.csv" "$work/slice.csv" | grep -q "relative L1" || fail "compare text"
# A dispersive index, and sampling instead of quadrature.
"$tool" eval --ior bk7 --wavelength 450 --method sampling --samples 20000 --res 16 \
    --csv "$work/bk7.csv" 2>/dev/null | grep -q "BK7" || fail "eval --ior bk7 does not name the index"

# contrast: C3's findings hold with the defaults; JSON has every mean.
"$tool" contrast >"$work/contrast.txt"
[ "$(grep -c ': yes' "$work/contrast.txt")" -eq 3 ] || fail "contrast findings: $(cat "$work/contrast.txt")"
"$tool" contrast --json >"$work/contrast.json"
python3 - "$work/contrast.json" <<'PY' || fail "contrast --json: $(head -c 600 "$work/contrast.json")"
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d["mean_contrast_by_theta_c"]) == 5 and len(d["mean_contrast_by_theta_r"]) == 4
assert [p["phi_s_deg"] for p in d["mean_contrast_by_phi_s"]] == ["0-90", "90-180"]
assert all(d["findings"].values()), d["findings"]
assert len(d["configurations"]) == 20
PY

# The sinusoid (C4 App. B): eval names it, contrast runs the orientation study
# for it, render draws Fig. 13's smileys.
"$tool" eval --model sinusoid --alpha-u 0 --alpha-v 0 --rho-d 0 --method sampling --samples 20000 \
    --res 16 --json --csv "$work/sin.csv" >"$work/sin.json" 2>/dev/null || fail "eval --model sinusoid"
grep -q '"model": "sinusoid(profile=product, A_um=9, lambda_u_um=150, lambda_v_um=50' "$work/sin.json" ||
    fail "eval --model sinusoid: $(cat "$work/sin.json")"
"$tool" contrast --model sinusoid --json >"$work/orient.json" || fail "contrast --model sinusoid"
python3 - "$work/orient.json" <<'PY2' || fail "contrast --model sinusoid: $(head -c 600 "$work/orient.json")"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["study"] == "orientation" and len(d["azimuths"]) == 8, d
assert 0.0 < d["mean_contrast"] < 1.0, d
PY2
"$tool" contrast --model sinusoid | grep -q "mean contrast" || fail "contrast --model sinusoid text"
"$tool" render --pattern smileys --res 48 -o "$work/smileys.png" 2>"$work/smileys.err" ||
    fail "render smileys: $(cat "$work/smileys.err")"
[ -s "$work/smileys.png" ] || fail "no smileys picture"

# render: a checkerboard picture.
"$tool" render --pattern checker --model ridged --theta-r 5 --res 64 --squares 4 \
    -o "$work/quad.png" 2>"$work/render.err" || fail "render: $(cat "$work/render.err")"
[ -s "$work/quad.png" ] || fail "no quad picture"

# Bad input: exit 1 and a message naming the problem; the old output untouched.
cp "$work/slice.csv" "$work/keep.csv"
expect_invalid() {
    local needle="$1"; shift
    set +e
    "$tool" "$@" >/dev/null 2>"$work/bad.err"
    local rc=$?
    set -e
    [ "$rc" -eq 1 ] || fail "$* gave exit code $rc, expected 1: $(cat "$work/bad.err")"
    grep -qi -- "$needle" "$work/bad.err" || fail "$*: message lacks '$needle': $(cat "$work/bad.err")"
    cmp -s "$work/slice.csv" "$work/keep.csv" || fail "$* touched the existing output"
}
expect_invalid "theta_r_deg = 95" eval --theta-r 95 --csv "$work/keep.csv"
expect_invalid "alpha_u = 0" eval --alpha-u 0 --csv "$work/keep.csv"
expect_invalid "theta_i = 90" eval --theta-i 90 --csv "$work/keep.csv"
expect_invalid "unknown model 'phong'" eval --model phong --csv "$work/keep.csv"
expect_invalid "--theta-r applies to --model ridged only" eval --model ggx --theta-r 5 --csv "$work/keep.csv"
expect_invalid "nothing to write" eval
expect_invalid "--res 0" eval --res 0 --csv "$work/keep.csv"
expect_invalid "--method 'exact'" eval --method exact --csv "$work/keep.csv"
expect_invalid "unknown name 'glass'" eval --ior glass --csv "$work/keep.csv"
expect_invalid "needs a dielectric" eval --ior gold --csv "$work/keep.csv"
expect_invalid "theta_l = 95" contrast --theta-l 95
expect_invalid "rotations needs at least 2" contrast --rotations 0
expect_invalid "--camera-tilts: 'x' is not a number" contrast --camera-tilts 0,x
expect_invalid "--tilt-plane 'diagonal'" contrast --tilt-plane diagonal
expect_invalid "--pattern 'stripes': allowed checker, smileys" render --pattern stripes -o "$work/q.png"
expect_invalid "camera_theta_deg = 95" render --camera-theta 95 -o "$work/q.png"
expect_invalid "--amplitude applies to --model sinusoid only" eval --model ggx --amplitude 2 --csv "$work/keep.csv"
expect_invalid "amplitude_um = 0" eval --model sinusoid --amplitude 0 --csv "$work/keep.csv"
expect_invalid "needs roughness" eval --model sinusoid --profile 1d --alpha-u 0 --alpha-v 0 --csv "$work/keep.csv"
expect_invalid "profile '2d' is unknown" eval --model sinusoid --profile 2d --csv "$work/keep.csv"
expect_invalid "--ridge-angles does not apply to --study orientation" contrast --model sinusoid --ridge-angles 5
expect_invalid "--study c3 varies the ridge angle" contrast --model sinusoid --study c3
expect_invalid "--light-theta does not apply to --study c3" contrast --light-theta 20
expect_invalid "--model does not apply to --pattern smileys" render --pattern smileys --model ggx -o "$work/q.png"
printf 'x,y\n1,2\n' >"$work/bad.csv"
expect_invalid "not a brdf slice" compare "$work/bad.csv" "$work/slice.csv"
"$tool" eval --res 12 --csv "$work/small.csv" >/dev/null 2>&1
expect_invalid "same grid" compare "$work/small.csv" "$work/slice.csv"
# Missing files and unwritable outputs are I/O errors (exit 3), found before any work.
set +e
"$tool" compare "$work/missing.csv" "$work/slice.csv" >/dev/null 2>"$work/io.err"; rc=$?
set -e
[ "$rc" -eq 3 ] || fail "a missing input gave exit code $rc, expected 3: $(cat "$work/io.err")"
set +e
"$tool" eval --csv "$work/missing/x.csv" >/dev/null 2>"$work/io.err"; rc=$?
set -e
[ "$rc" -eq 3 ] || fail "an unwritable output gave exit code $rc, expected 3: $(cat "$work/io.err")"
grep -q "missing" "$work/io.err" || fail "the message does not name the folder: $(cat "$work/io.err")"
# Unknown options are usage errors (exit 2).
set +e
"$tool" eval --no-such-option >/dev/null 2>&1; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "an unknown option gave exit code $rc, expected 2"
echo "brdf_app_test: ok"

#!/usr/bin/env bash
# mie-fit end to end: sphere prints Du (2004) case k; forward writes a spectrum
# that fit takes back (all outputs written, the truth of the recipe recovered);
# bad input is refused with exit code 1 naming file and line; a missing file
# is exit 3; a fit stopped early exits 6 and still writes its files; an
# existing output is not touched by a refused run.
# mie_fit_app_test.sh MIE_FIT WORK_DIR
set -euo pipefail
tool="$1"; work="$2"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "mie_fit_app_test: FAIL: $*" >&2; exit 1; }

"$tool" --help | grep -q "Exit codes" || fail "--help lacks the exit codes"
"$tool" --help | grep -q "did not converge" || fail "--help lacks exit code 6"

# Du 2004 Table 1, case k: m = 10 + 10i (either sign), x = 1.
"$tool" sphere --m 10-10i --x 1 --json >"$work/sphere.json"
python3 - "$work/sphere.json" <<'PY' || fail "sphere: $(cat "$work/sphere.json")"
import json, sys
d = json.load(open(sys.argv[1]))
assert abs(d["Qext"] - 2.532993) < 2e-6 and abs(d["Qsca"] - 2.049405) < 2e-6, d
PY

"$tool" forward --mode casein:0.025,0.057,0.043 --mode fat:0.012,0.82,0.49 \
    --from 465 --to 945 --step 10 -o "$work/milk.csv" 2>"$work/forward.err" ||
    fail "forward: $(cat "$work/forward.err")"
grep -q "extrapolated" "$work/forward.err" || fail "forward does not note the water extrapolation"
[ "$(head -1 "$work/milk.csv")" = "wavelength_nm,mus_prime_per_cm,mus_per_cm,mua_per_cm,g,mus_prime_casein_per_cm,mus_prime_fat_per_cm" ] ||
    fail "forward header: $(head -1 "$work/milk.csv")"
[ "$(wc -l <"$work/milk.csv")" -eq 50 ] || fail "forward rows: $(wc -l <"$work/milk.csv")"
cut -d, -f1,2 "$work/milk.csv" >"$work/spectrum.csv"

# C2's recipe (known v, σ/µ >= 0.3) on a noise-free spectrum: the truth back.
"$tool" fit "$work/spectrum.csv" --preset milk --fix-v --mode casein:0.025,0.1,0.03 \
    --mode fat:0.012,0.5,0.4 --min-cv 0.3 --starts 8 --json -o "$work/fit" \
    >"$work/fit.json" 2>"$work/fit.err" || fail "fit: $(cat "$work/fit.err")"
for f in fit.json fitted_spectrum.csv fit.png size_by_volume.png size_by_number.png; do
    [ -s "$work/fit/$f" ] || fail "fit did not write $f"
done
python3 - "$work/fit.json" <<'PY' || fail "fit result: $(head -c 2000 "$work/fit.json")"
import json, sys
d = json.load(open(sys.argv[1]))
m = {x["name"]: x for x in d["modes"]}
assert d["converged"]
assert abs(m["casein"]["mean_um"] / 0.057 - 1) < 0.01, m["casein"]
assert abs(m["fat"]["mean_um"] / 0.82 - 1) < 0.05, m["fat"]
assert len(d["minima"]) >= 1 and d["minima"][0]["cost"] == d["cost"]
PY

# Bad input: exit 1, file and line named, nothing written.
printf "wavelength_nm,mus\n500,10\n500,11\n" >"$work/dup.csv"
set +e
"$tool" fit "$work/dup.csv" --preset milk -o "$work/dup" 2>"$work/dup.err"; rc=$?
set -e
[ "$rc" -eq 1 ] || fail "duplicate wavelength: exit $rc"
grep -q "dup.csv:3" "$work/dup.err" || fail "duplicate wavelength: $(cat "$work/dup.err")"
printf "500,10\n510,-2\n520,9\n" >"$work/neg.csv"
set +e
"$tool" fit "$work/neg.csv" --preset milk 2>"$work/neg.err"; rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "neg.csv:2" "$work/neg.err" || fail "negative µ′s: exit $rc, $(cat "$work/neg.err")"
set +e
"$tool" fit "$work/missing.csv" --preset milk 2>/dev/null; rc=$?
set -e
[ "$rc" -eq 3 ] || fail "missing file: exit $rc"
set +e
"$tool" fit "$work/spectrum.csv" --preset milk --host water 2>"$work/host.err"; rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "700" "$work/host.err" || fail "strict host outside its domain: exit $rc"

# A refused run leaves an existing output alone.
cp "$work/fit/fit.json" "$work/before.json"
set +e
"$tool" fit "$work/dup.csv" --preset milk -o "$work/fit" 2>/dev/null
set -e
cmp -s "$work/fit/fit.json" "$work/before.json" || fail "a refused run changed fit.json"

# Not converged: exit 6, outputs still written.
set +e
"$tool" fit "$work/spectrum.csv" --preset milk --starts 1 --max-iterations 1 -o "$work/early" \
    >/dev/null 2>"$work/early.err"; rc=$?
set -e
[ "$rc" -eq 6 ] || fail "early stop: exit $rc"
[ -s "$work/early/fit.json" ] || fail "early stop wrote no fit.json"
grep -q "did not converge" "$work/early.err" || fail "early stop: $(cat "$work/early.err")"
echo "mie_fit_app_test: ok"

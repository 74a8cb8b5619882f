#!/usr/bin/env bash
# dlp-slice end to end: slicing a cube to an SL1 archive and a PNG stack,
# reading the archive back, and the refusals before any work (exit 1 with a
# message naming the problem, outputs untouched).
#   app_test.sh DLP_SLICE WORK_DIR
set -euo pipefail
tool="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# A 2 × 1.5 × 0.5 mm box (mm, as STL and OBJ files usually are), and the same
# with one face missing.
cat >box.obj <<'OBJ'
v 0 0 0
v 2 0 0
v 0 1.5 0
v 2 1.5 0
v 0 0 0.5
v 2 0 0.5
v 0 1.5 0.5
v 2 1.5 0.5
f 1 3 4 2
f 5 6 8 7
f 1 2 6 5
f 3 7 8 4
f 1 5 7 3
f 2 4 8 6
OBJ
head -n 13 box.obj >open.obj
# Two copies of the box, the second shifted into the first: they cross.
{ cat box.obj; sed -n '1,8p' box.obj | awk '{print "v", $2 + 1, $3 + 0.5, $4 + 0.2}';
  sed -n '9,14p' box.obj | awk '{print "f", $2 + 8, $3 + 8, $4 + 8, $5 + 8}'; } >crossing.obj

"$tool" slice box.obj -o box.sl1 --json >box.json
grep -q '"layers": 28' box.json || fail "0.5 mm at 18 µm is 28 layers: $(cat box.json)"
# Exact mode: the sliced volume is the box's 1.5 mm³ (1.5e9 µm³).
python3 - box.json <<'PY' || fail "volume"
import json, sys
s = json.load(open(sys.argv[1]))
v = s["volume"]
assert abs(v["mesh_um3"] - 1.5e9) < 1e3, v
assert abs(v["sliced_relative_error"]) < 1e-7, v
PY
"$tool" info box.sl1 --json >info.json
grep -q '"layers": 28' info.json || fail "info: $(cat info.json)"
"$tool" info box.sl1 >info.txt
grep -q "28 layers of 2560×1600" info.txt || fail "info text: $(head -1 info.txt)"
"$tool" slice box.obj -o stack/ --aa 3d --subslices 4 --bits 4 --dither --pattern noise:A=2,B=16 \
    --printer dlp9000-2x >/dev/null
[ -f stack/00000.png ] && [ -f stack/00027.png ] && [ ! -f stack/00028.png ] || fail "stack files"

# Calibration, the cure fit and the prediction.
"$tool" calibrate --pattern checker -o checker.png | grep -q "checker calibration image" \
    || fail "calibrate"
python3 - <<'PY'
import math
with open("heights.csv", "w") as f:
    f.write("intensity,height_um\n")
    for k in range(40, 256, 8):
        i = k / 255
        f.write(f"{k},{17.71 + 10.24 * math.log(i + 0.01):.4f}\n")
PY
"$tool" fit-cure heights.csv --json >fit.json
python3 - <<'PY' || fail "fit-cure: $(cat fit.json)"
import json
f = json.load(open("fit.json"))
assert abs(f["alpha_um"] - 17.71) < 1e-3 and abs(f["beta_um"] - 10.24) < 1e-3, f
PY
"$tool" predict --pattern noise:A=2,B=16 --size 500x500 -o surface.exr --json >predict.json
[ -f surface.exr ] && grep -q '"sq_um"' predict.json || fail "predict"

expect_refusal() {  # expect_refusal PATTERN ARGS...: exit 1, stderr matches
    local pattern="$1"; shift
    set +e
    "$tool" "$@" >out.txt 2>err.txt
    local rc=$?
    set -e
    [ $rc -eq 1 ] || fail "exit $rc (want 1) for: $* ($(cat err.txt))"
    grep -q "$pattern" err.txt || fail "no '$pattern' in: $(cat err.txt)"
}
cp box.sl1 keep.sl1
expect_refusal "boundary edge" slice open.obj -o box.sl1
expect_refusal "intersects itself" slice crossing.obj -o box.sl1
expect_refusal "does not fit the build area" slice box.obj --scale 20000 -o box.sl1
expect_refusal "layer_um = 0" slice box.obj --layer-um 0 -o box.sl1
expect_refusal "layer_um = -3" slice box.obj --layer-um -3 -o box.sl1
expect_refusal "more than the 18 µm layer" slice box.obj --pattern ridges:30,100 -o box.sl1
expect_refusal "expected 2d, 3d or exact" slice box.obj --aa 4d -o box.sl1
cmp -s box.sl1 keep.sl1 || fail "a refused run changed the existing archive"
ls | grep -q tmp && fail "temporary files left: $(ls)"

# Optional: PrusaSlicer's own archive of the box reads back here.
if command -v prusa-slicer >/dev/null; then
    python3 - <<'PY'
import struct
# box.obj as binary STL (PrusaSlicer's CLI does not read OBJ quads reliably).
v = [(0,0,0),(2,0,0),(0,1.5,0),(2,1.5,0),(0,0,0.5),(2,0,0.5),(0,1.5,0.5),(2,1.5,0.5)]
quads = [(1,3,4,2),(5,6,8,7),(1,2,6,5),(3,7,8,4),(1,5,7,3),(2,4,8,6)]
tris = [t for q in quads for t in ((q[0],q[1],q[2]),(q[0],q[2],q[3]))]
with open("box.stl", "wb") as f:
    f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
    for t in tris:
        f.write(struct.pack("<12fH", 0, 0, 0, *v[t[0]-1], *v[t[1]-1], *v[t[2]-1], 0))
PY
    prusa-slicer --export-sla --printer-technology SLA --no-supports-enable --no-pad-enable \
        --layer-height 0.018 --display-pixels-x 2560 --display-pixels-y 1600 \
        --display-width 19.3024 --display-height 12.064 --display-orientation landscape \
        --bed-shape 0x0,19.3024x0,19.3024x12.064,0x12.064 -o prusa.sl1 box.stl >/dev/null 2>&1 \
        || fail "prusa-slicer could not slice the box"
    "$tool" info prusa.sl1 >prusa_info.txt || fail "reading PrusaSlicer's archive"
    grep -q "layers of 2560×1600" prusa_info.txt || fail "PrusaSlicer's archive: $(head -1 prusa_info.txt)"
else
    echo "prusa-slicer not installed: skipping the PrusaSlicer archive check"
fi
echo "dlp-slice app test passed"

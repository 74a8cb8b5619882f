#!/usr/bin/env bash
# The error table of docs/tools/brdf.md ("Analytic against simulated"): slices
# of the ridged model (brdf eval) against bsdfgen GS on the explicit ridged
# mesh with C3's geometry (pitch faces at θr, walls perpendicular to them), bin
# by bin (brdf compare). Prints a Markdown table.
#   analytic_vs_simulated.sh BRDF BSDFGEN WORK_DIR [SAMPLES]
# Like with like: the mesh's facets are sharp, so the model gets α = 1e-4
# (a lobe of ~0.01°, a mirror for 33×33 bins) and its bins are estimated by
# sampling (brdf eval --method sampling), as bsdfgen's are, so that a lobe
# near a bin edge lands where the mesh's mirror direction does; ρd = 0 (the
# mesh has no subsurface); mesh ridges along x = the model rotated by
# phi_s = 180°. Relative L1 and noise L1 are of the model (A) against the
# mesh (B) as the slices stand, not corrected by cos θr.
set -euo pipefail
brdf="$1"; bsdfgen="$2"; work="$3"; samples="${4:-1e6}"
mkdir -p "$work"
echo "| θr | θi | φi (lit side) | E model | E mesh ± σ | E model/mesh | 1/cos θr | rel. L1 | noise L1 | peak shift |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for tr in 5 10 20; do
    for ti in 0 30 60; do
        for pi in 270 0 90; do
            [ "$ti" = 0 ] && [ "$pi" != 270 ] && continue
            case "$pi" in 270) side="facets" ;; 0) side="along ridges" ;; 90) side="walls" ;; esac
            wall=$((90 - tr))
            "$bsdfgen" run --generate "ridged:theta-r=$tr,pitch=100,size=100,back-wall=$wall" \
                --material dielectric:1.5 --mode GS --crease 0 --theta-i "$ti" --phi-i "$pi" \
                --res 33 --samples "$samples" --quiet -o "$work/sim.bsdf" >/dev/null 2>&1
            "$brdf" eval --model ridged --theta-r "$tr" --alpha-u 1e-4 --alpha-v 1e-4 --ior 1.5 \
                --rho-d 0 --theta-i "$ti" --phi-i "$pi" --phi-s 180 --res 33 --method sampling \
                --samples "$samples" \
                --csv "$work/ana.csv" >/dev/null 2>&1
            "$brdf" compare "$work/ana.csv" "$work/sim.bsdf" --json >"$work/cmp.json"
            "$bsdfgen" info --json "$work/sim.bsdf" >"$work/info.json"
            python3 - "$tr" "$ti" "$pi ($side)" "$work/cmp.json" "$work/info.json" <<'PY'
import json, math, sys
tr, ti, side, cmp_path, info_path = sys.argv[1:]
c = json.load(open(cmp_path))
s = json.load(open(info_path))["slices"][0]
sigma = s["energy_standard_error"]["reflected_direct"]
ratio = c["energy_a"] / c["energy_b"] if c["energy_b"] > 0 else float("nan")
print(f"| {tr}° | {ti}° | {side} | {c['energy_a']:.4f} | {c['energy_b']:.4f} ± {sigma:.4f} | "
      f"{ratio:.3f} | {1 / math.cos(math.radians(float(tr))):.3f} | {c['relative_l1']:.3f} | "
      f"{c['noise_l1_b']:.3f} | {c['peak_shift_deg']:.1f}° |")
PY
        done
    done
done

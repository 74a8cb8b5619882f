#!/usr/bin/env bash
# Sets up (Debian packages), builds the tools (Release) and runs the main job on
# a built-in example, then says where the outputs are.
#
#   scripts/demo.sh [OUTPUT_DIR]      default: out/demo
#
# The main job: bsdfgen's embedded default, a HEMISPHERES patch of glass,
# path traced (geometric optics, all bounces) at three incident angles into a
# BSDF file with pictures of every slice (out/demo/bsdfgen/). Then the
# supporting tools: the spectral tool (Fresnel curves of N-BK7 and gold, a
# colour, water's index, sunlight's coherence length, the spectral sampling)
# and the microgeom tool (a hemisphere patch subdivided, roughened, pictured),
# and the DLP slicer (examples/meshes/dome.obj to an SL1 archive and, with a
# noise pattern, a PNG stack; a predicted printed surface).
set -euo pipefail
source "$(dirname "$0")/common.sh"

case "${1:-}" in -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
out="${1:-${MICROSCATTER_ROOT}/out/demo}"

ensure_packages
mkdir -p "${MICROSCATTER_ROOT}/build" "${POCL_CACHE_DIR}" "$out"
release="${MICROSCATTER_ROOT}/build/release"
log "building the tools in ${release}"
configure_build "$release" -DCMAKE_BUILD_TYPE=Release
build "$release" spectral_app microgeom_app bsdfgen_app dlp-slice_app
bin="$release/bin"

log "running the main job: bsdfgen demo; outputs in $out/bsdfgen"
"$bin/bsdfgen" demo -o "$out/bsdfgen"
"$bin/bsdfgen" info "$out/bsdfgen/hemispheres.bsdf" | tee "$out/bsdfgen/hemispheres_info.txt"

log "running the spectral tool; outputs in $out"
"$bin/spectral" fresnel --ior bk7 --wavelength 550 --step 10 \
    --plot "$out/fresnel_bk7.png" --csv "$out/fresnel_bk7.csv" | tee "$out/fresnel_bk7.txt"
"$bin/spectral" fresnel --ior gold --wavelength 550 --step 10 \
    --plot "$out/fresnel_gold.png" --json >"$out/fresnel_gold.json"
"$bin/spectral" xyz "${MICROSCATTER_ROOT}/examples/spectra/synthetic_orange.csv" \
    | tee "$out/synthetic_orange_colour.txt"
"$bin/spectral" ior --model water --from 400 --to 700 --step 25 >"$out/water_ior.csv"
"$bin/spectral" coherence --source sun --wavelength 550 | tee "$out/sunlight_coherence.txt"
"$bin/spectral" sampling --count 8 | tee "$out/spectral_sampling.txt"

log "running the microgeom tool"
"$bin/microgeom" generate hemispheres -o "$out/hemispheres.ply" --preview "$out/hemispheres.png"
"$bin/microgeom" subdivide "$out/hemispheres.ply" --max-edge 0.3 -o "$out/hemispheres_fine.ply"
"$bin/microgeom" noise "$out/hemispheres_fine.ply" --sq 0.0136 --scale 0.5 --seed 1 \
    -o "$out/hemispheres_rough.ply" --preview "$out/hemispheres_rough.png"
"$bin/microgeom" info "$out/hemispheres_rough.ply" | tee "$out/hemispheres_rough_info.txt"

log "running the DLP slicer on examples/meshes/dome.obj; outputs in $out/dlp"
mkdir -p "$out/dlp"
"$bin/dlp-slice" slice "${MICROSCATTER_ROOT}/examples/meshes/dome.obj" --printer dlp9000-1x \
    -o "$out/dlp/dome.sl1" | tee "$out/dlp/dome_slice.txt"
"$bin/dlp-slice" slice "${MICROSCATTER_ROOT}/examples/meshes/dome.obj" --printer dlp9000-2x \
    --pattern noise:A=0.625,B=32 -o "$out/dlp/dome_noise/" | tee "$out/dlp/dome_noise_slice.txt"
"$bin/dlp-slice" info "$out/dlp/dome.sl1" | head -n 1
"$bin/dlp-slice" predict --pattern noise:A=2,B=16 --size 1000x1000 -o "$out/dlp/noise_surface.exr"

log "done. Outputs in $out:"
ls -1 "$out" | sed 's/^/  /' >&2

#!/usr/bin/env bash
# Regenerates the model-comparison pictures of docs/figures_c5.md (thesis C5,
# Figs 9, 11, 13-15): for four demo surfaces, one bsdfgen run in each mode
# GS, GM, WS, WM, sliced to a linear-RGB and a log2 picture, assembled into one
# strip per surface (columns GS | GM | WS | WM, rows RGB and log2).
#
#   scripts/figures_c5.sh [--quick] [BIN_DIR [OUTPUT_DIR]]
#
#   BIN_DIR     the built tools (bsdfgen, microgeom); default build/release/bin
#   OUTPUT_DIR  where the strips and timings.txt go; default docs/images/c5
#   --quick     a tiny version (coarse meshes, 2 wavelengths, 32^2 bins) that
#               checks the pipeline in well under a minute
#
# Needs oiiotool (Debian: openimageio-tools) and the DejaVu fonts
# (fonts-dejavu-core), both in scripts/packages.txt. The full set takes about
# 7-8 minutes on 2 shared CPU cores; bsdfgen runs under nice. Temporary files
# (meshes, BSDF files, single slices, logs) live in a mktemp folder removed at
# exit (FIGURES_C5_KEEP_TMP=1 keeps it, to look at the BSDF files).
set -euo pipefail
source "$(dirname "$0")/common.sh"

usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; }

quick=0
positional=()
for arg in "$@"; do
    case "$arg" in
        --quick) quick=1 ;;
        -h|--help) usage; exit 0 ;;
        -*) usage >&2; die "unknown option $arg" ;;
        *) positional+=("$arg") ;;
    esac
done
[ ${#positional[@]} -le 2 ] || { usage >&2; die "at most two arguments: BIN_DIR OUTPUT_DIR"; }
bin="${positional[0]:-${MICROSCATTER_ROOT}/build/release/bin}"
out="${positional[1]:-${MICROSCATTER_ROOT}/docs/images/c5}"

bsdfgen="$bin/bsdfgen"
microgeom="$bin/microgeom"
for tool in "$bsdfgen" "$microgeom"; do
    [ -x "$tool" ] || die "$tool not found or not executable (build the tools, or give BIN_DIR)"
done
command -v oiiotool >/dev/null || die "oiiotool not found: install openimageio-tools (scripts/packages.txt)"
font_dir=/usr/share/fonts/truetype/dejavu
font="$font_dir/DejaVuSans.ttf"
font_bold="$font_dir/DejaVuSans-Bold.ttf"
if [ ! -r "$font" ] || [ ! -r "$font_bold" ]; then
    die "$font not found: install fonts-dejavu-core (scripts/packages.txt)"
fi

mkdir -p "$out"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/figures_c5.XXXXXX")"
if [ "${FIGURES_C5_KEEP_TMP:-0}" = 1 ]; then
    trap 'log "kept the temporary files in $tmp"' EXIT
else
    trap 'rm -rf "$tmp"' EXIT
fi

timings="$out/timings.txt"
start_all=$SECONDS
step() { log "[$((SECONDS - start_all)) s] $*"; }

# ---------------------------------------------------------------------------
# Settings shared by every surface. The full set follows the thesis (C5 §6):
# four bands over 400-700 nm (the thesis uses eight), the sun's coherence
# (sigma = 50/6 um) where the facet integral affords it.
if [ "$quick" -eq 1 ]; then
    res=32; wavelengths=450,600; samples=2.6e5; sun=1um; sun_text="sigma 1 um"
else
    res=96; wavelengths=400:700:4; samples=2e6; sun=sun; sun_text="sun, sigma 8.33 um"
fi
modes=(GS GM WS WM)

{
    printf '# scripts/figures_c5.sh%s, %s, %s\n' "$([ "$quick" -eq 1 ] && echo ' --quick')" \
        "$(date -u +%Y-%m-%dT%H:%MZ)" "$("$bsdfgen" --version 2>&1 | head -n 1)"
    printf '# machine: %s, %s cores, load at start %s\n' "$(uname -m)" "$(nproc)" \
        "$(cut -d' ' -f1-3 /proc/loadavg)"
    printf '# surface mode seconds(bsdfgen) wall_s  per slice: theta_i side lambda reflected transmitted lost\n'
} >"$timings"

# run_mode NAME TAG MODE MESH ARGS...: one bsdfgen run into $tmp/NAME_TAG.bsdf, its
# log in $tmp/NAME_TAG.log, its cost appended to timings.txt.
run_mode() {
    local name="$1" tag="$2" mode="$3" mesh="$4"; shift 4
    local file="$tmp/${name}_${tag}.bsdf" logf="$tmp/${name}_${tag}.log"
    local t0=$SECONDS
    step "$name $tag: bsdfgen run --geometry $(basename "$mesh") --mode $mode --res $res" \
        "--wavelengths $wavelengths $*"
    if ! nice -n 10 "$bsdfgen" run --geometry "$mesh" --mode "$mode" --res "$res" \
            --wavelengths "$wavelengths" --quiet "$@" -o "$file" >"$logf.table" 2>"$logf"; then
        cat "$logf" >&2
        die "bsdfgen run failed for $name $tag (log above)"
    fi
    # The tool's choices and warnings, as it printed them.
    grep -E '^bsdfgen: (warning|wave optics|boundary|wrote)' "$logf" | cut -c1-240 \
        | sed 's/^/    /' >&2 || true
    local secs
    secs=$(sed -n 's/^bsdfgen: wrote .*slices, \([0-9.]*\) s).*/\1/p' "$logf")
    printf '%s %s %s %s\n' "$name" "$tag" "${secs:-?}" "$((SECONDS - t0))" >>"$timings"
    awk 'NR > 1 { printf "    %s %s %s %s %s %s\n", $1, $3, $4, $5, $6, $8 }' \
        "$logf.table" >>"$timings"
}

# slice_pictures NAME TAG THETA EXPOSURE [--below]: RGB and log2 PNGs of one slice.
# --quick takes the pictures the run wrote (--pictures, auto exposure) instead:
# every process start costs most of a second on the shared machine.
slice_pictures() {
    local name="$1" mode="$2" theta="$3" exposure="$4" tag="" side=()
    [ -n "${5:-}" ] && { tag="_below"; side=(--below); }
    local file="$tmp/${name}_${mode}.bsdf" base="$tmp/${name}${tag}_${mode}"
    if [ "$quick" -eq 1 ]; then
        local pattern="${tag:-[0-9]}"  # above: ..._phi000.00_rgb.png; below: ..._below_rgb.png
        # shellcheck disable=SC2086  # the pattern is a glob
        cp "$tmp/pictures_${name}_${mode}/"*${pattern}_rgb.png "${base}_rgb.png"
        # shellcheck disable=SC2086
        cp "$tmp/pictures_${name}_${mode}/"*${pattern}_log2.png "${base}_log.png"
        return
    fi
    "$bsdfgen" slice "$file" --theta-i "$theta" ${side[@]+"${side[@]}"} --exposure "$exposure" \
        -o "${base}_rgb.png" 2>>"$tmp/slices.log"
    "$bsdfgen" slice "$file" --theta-i "$theta" ${side[@]+"${side[@]}"} --log \
        -o "${base}_log.png" 2>>"$tmp/slices.log"
}

# size_of PNG: "WIDTH HEIGHT" from the IHDR chunk (bytes 16-23, big-endian),
# without starting a process that loads an image library.
size_of() {
    od -An -tu1 -j16 -N8 "$1" | awk '{ print $1*16777216 + $2*65536 + $3*256 + $4, $5*16777216 + $6*65536 + $7*256 + $8 }'
}

# assemble PNG TITLE FOOTER PREVIEW INFO_FILE PANEL_BASE COLUMN[:LABEL]...
# Columns of PANEL_BASE_COLUMN_rgb.png over PANEL_BASE_COLUMN_log.png, each
# labelled LABEL (default COLUMN); a left column with the mesh preview and the
# settings (one line of INFO_FILE a text line); a title above, a footer below.
# oiiotool 2.4 draws the bytes of non-ASCII text as wrong glyphs: ASCII only.
assemble() {
    local png="$1" title="$2" footer="$3" preview="$4" info="$5" base="$6"; shift 6
    local columns=("$@") keys=() labels=() c
    for c in "${columns[@]}"; do keys+=("${c%%:*}"); labels+=("${c#*:}"); done
    local rw rh lw lh pw ph
    read -r rw rh <<<"$(size_of "${base}_${keys[0]}_rgb.png")"
    read -r lw lh <<<"$(size_of "${base}_${keys[0]}_log.png")"
    read -r pw ph <<<"$(size_of "$preview")"
    local cw=$(( lw > rw ? lw : rw ))
    local margin=16 title_h=56 label_h=40 gap=8 footer_h=44
    local left_w=$(( pw > 300 ? pw : 300 ))
    local width=$(( margin + left_w + margin + ${#keys[@]} * cw + margin ))
    local row1=$(( title_h + label_h ))
    local row2=$(( row1 + rh + gap ))
    local height=$(( row2 + lh + footer_h ))
    local args=(--pattern "constant:color=0.07,0.07,0.08" "${width}x${height}" 3)
    local x=$(( margin + left_w + margin )) k
    for k in "${!keys[@]}"; do
        args+=("${base}_${keys[$k]}_rgb.png" --swap --paste "+${x}+${row1}")
        args+=("${base}_${keys[$k]}_log.png" --swap --paste "+${x}+${row2}")
        args+=("--text:x=$(( x + 12 )):y=$(( title_h + 28 )):size=28:color=1,0.9,0.5:font=$font_bold"
               "${labels[$k]}")
        x=$(( x + cw ))
    done
    args+=("$preview" --swap --paste "+${margin}+${row1}")
    args+=("--text:x=$margin:y=38:size=28:color=1,1,1:font=$font_bold" "$title")
    local y=$(( row1 + ph + 30 )) line
    while IFS= read -r line; do
        args+=("--text:x=$margin:y=$y:size=18:color=0.85,0.85,0.85:font=$font" "$line")
        y=$(( y + 25 ))
    done <"$info"
    args+=("--text:x=$margin:y=$(( height - 16 )):size=18:color=0.75,0.75,0.75:font=$font"
           "$footer")
    oiiotool "${args[@]}" -d uint8 -o "$png"
}

footer_text="Top row: linear sRGB from the bands ($([ "$quick" -eq 1 ] && echo 'auto exposure' || echo 'one exposure across the row')). Bottom row: log2 of the luminance-weighted f over 2^-10..2^10 1/sr.  Left disc: reflection (upper hemisphere); right disc: transmission (lower); direction cosines x right, y up."

# surface NAME THETA EXPOSURE TITLE INFO MESH SIDES -- RUN_ARGS... -- WAVE_ARGS...
# The four modes of one surface; SIDES is "above" or "both" (then a second
# strip for the light from below). WAVE_ARGS go to WS and WM only.
surface() {
    local name="$1" theta="$2" exposure="$3" title="$4" info="$5" mesh="$6" sides="$7"
    shift 7
    local run_args=() wave_args=()
    [ "${1:-}" = "--" ] && shift
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do run_args+=("$1"); shift; done
    [ $# -gt 0 ] && shift
    wave_args=("$@")
    local m extra
    for m in "${modes[@]}"; do
        extra=()
        [[ "$m" == W* ]] && extra=("${wave_args[@]}")
        [ "$quick" -eq 1 ] && extra+=(--pictures "$tmp/pictures_${name}_${m}")
        run_mode "$name" "$m" "$m" "$mesh" --theta-i "$theta" --side "$sides" \
            --samples "$samples" "${run_args[@]}" ${extra[@]+"${extra[@]}"}
        slice_pictures "$name" "$m" "$theta" "$exposure"
        [ "$sides" = both ] && slice_pictures "$name" "$m" "$theta" "$exposure" --below
    done
    "$microgeom" preview "$mesh" --width 300 --height 240 -o "$tmp/${name}_preview.png" \
        2>>"$tmp/meshes.log"
    printf '%s\n' "$info" | tr '|' '\n' >"$tmp/${name}_info.txt"
    step "$name: assembling $out/c5_${name}.png"
    assemble "$out/c5_${name}.png" "$title" "$footer_text" "$tmp/${name}_preview.png" \
        "$tmp/${name}_info.txt" "$tmp/${name}" "${modes[@]}"
    if [ "$sides" = both ]; then
        step "$name: assembling $out/c5_${name}_below.png (light from inside the material)"
        assemble "$out/c5_${name}_below.png" "$title, light from below (inside the material)" \
            "Light from inside the material: left disc outward transmission (into the air), right disc inward reflection; rows as in the other strips." \
            "$tmp/${name}_preview.png" "$tmp/${name}_info.txt" "$tmp/${name}_below" "${modes[@]}"
    fi
}

log_mesh() {  # the size of the mesh microgeom wrote last
    sed -n 's/^microgeom: wrote \(.*\)/    \1/p' "$tmp/meshes.log" | tail -n 1 >&2
}

# white F: the info line saying which f is white in the RGB row.
white() {
    if [ "$quick" -eq 1 ]; then echo "RGB: auto exposure per panel"; else echo "RGB: f = $1 /sr is white"; fi
}

# ---------------------------------------------------------------------------
# HEMISPHERES (C5 Fig. 11): a periodic 2 x 2 array of silver caps at 55 deg.
if [ "$quick" -eq 1 ]; then edge=0.5; else edge=0.25; fi
step "hemispheres: mesh"
"$microgeom" generate hemispheres --radius 1 --spacing 2.5 --size 5x5 --resolution "$edge" \
    -o "$tmp/hemispheres.ply" 2>>"$tmp/meshes.log"
log_mesh
surface hemispheres 55 0.5 "HEMISPHERES, silver, theta_i = 55 deg" \
    "caps r = 1 um, spacing 2.5 um|periodic tile 5 x 5 um|edges <= $edge um|conductor:silver|wavelengths $wavelengths nm|${res}x$res bins a hemisphere|coherence: $sun_text|wave: facet integral|$(white 2)" \
    "$tmp/hemispheres.ply" above \
    -- --material conductor:silver \
    -- --coherence "$sun" --integrator facet

# The thesis' Monte Carlo estimator of the same WS slice at the thesis' budget
# (5 M samples a slice) beside the facet integral: what its noise floor does.
# (Not in --quick.)
if [ "$quick" -eq 0 ]; then
    mc_samples=5e6
    run_mode hemispheres WSmc WS "$tmp/hemispheres.ply" --theta-i 55 --side above \
        --material conductor:silver --coherence sun --integrator mc --samples "$mc_samples"
    slice_pictures hemispheres WSmc 55 0.5
    printf '%s\n' "WS, two integrators:" "facet: closed-form phase" "integral over each triangle" \
        "mc: the thesis' estimator," "$mc_samples samples a slice" "$(white 2)" \
        >"$tmp/hemispheres_mc_info.txt"
    step "hemispheres: assembling $out/c5_hemispheres_ws_mc.png"
    cp "$tmp/hemispheres_WS_rgb.png" "$tmp/hemispheres_WSfacet_rgb.png"
    cp "$tmp/hemispheres_WS_log.png" "$tmp/hemispheres_WSfacet_log.png"
    assemble "$out/c5_hemispheres_ws_mc.png" "HEMISPHERES, WS: facet integral vs Monte Carlo" \
        "The WS slice of c5_hemispheres.png by both integrators; Monte Carlo's |I|^2 is debiased and clamped at 0 per bin." \
        "$tmp/hemispheres_preview.png" "$tmp/hemispheres_mc_info.txt" "$tmp/hemispheres" \
        "WSfacet:WS, facet integral" "WSmc:WS, Monte Carlo ($mc_samples)"
fi

# OVERHANG with ground noise (C5 Figs 7-9): 2 x 2 aluminium caps with undercuts,
# subdivided and displaced by noise of S*q = 13.82 nm (Fig. 9 g-l). The noise
# does not tile, so the patch is open: its window is fitted into the patch.
if [ "$quick" -eq 1 ]; then edge=0.6; else edge=0.3; fi
step "overhang: mesh with ground noise"
"$microgeom" generate overhang --radius 1.5 --center-height 0.75 --spacing 4 --size 8x8 \
    --resolution "$edge" -o "$tmp/overhang_smooth.ply" 2>>"$tmp/meshes.log"
"$microgeom" noise "$tmp/overhang_smooth.ply" --sq 0.01382 --scale 1 --seed 1 \
    -o "$tmp/overhang.ply" 2>>"$tmp/meshes.log"
log_mesh
surface overhang 55 0.5 "OVERHANG + ground noise, aluminium, theta_i = 55 deg" \
    "caps R = 1.5 um, centre 0.75 um up,|spacing 4 um; open patch 8 x 8 um|edges <= $edge um|ground noise S*q 13.82 nm, scale 1 um|conductor:aluminium|wavelengths $wavelengths nm|${res}x$res bins a hemisphere|coherence sigma 1.33 um (6 sigma = patch)|wave: facet integral|$(white 2)" \
    "$tmp/overhang.ply" above \
    -- --material conductor:aluminium \
    -- --coherence 1.33um --integrator facet

# RIDGED dielectric (C5 Figs 12-13): N-BK7 sawtooth, pitch 4 um, normal
# incidence. The ridges run along x, so a 0.5 um slice along them tiles.
if [ "$quick" -eq 1 ]; then edge=0.5; else edge=0.2; fi
step "ridged: mesh"
"$microgeom" generate ridged --theta-r 20 --back-wall 40 --pitch 4 --axis x --size 0.5x4 \
    --resolution "$edge" -o "$tmp/ridged.ply" 2>>"$tmp/meshes.log"
log_mesh
surface ridged 0 0.02 "RIDGED, N-BK7 glass, theta_i = 0 deg" \
    "ridge angle 20 deg, back wall 40 deg,|pitch 4 um (ridges along x)|periodic tile 0.5 x 4 um|edges <= $edge um|dielectric:bk7|wavelengths $wavelengths nm|${res}x$res bins a hemisphere|coherence: $sun_text|wave: facet integral|$(white 50)" \
    "$tmp/ridged.ply" above \
    -- --material dielectric:bk7 \
    -- --coherence "$sun" --integrator facet

# AXICON (C5 Figs 12, 14-15): one elongated half-ellipsoid (0.4 x 0.45 x 0.3 um)
# of a 1 um lattice, index 2, normal incidence from both sides.
if [ "$quick" -eq 1 ]; then edge=0.15; sides=above; else edge=0.075; sides=both; fi
step "axicon: mesh"
"$microgeom" generate axicon --radius-x 0.4 --radius-y 0.45 --height 0.3 --spacing-x 1 \
    --spacing-y 1 --size 1x1 --resolution "$edge" -o "$tmp/axicon.ply" 2>>"$tmp/meshes.log"
log_mesh
surface axicon 0 0.1 "AXICON, n = 2, theta_i = 0 deg" \
    "half-ellipsoid 0.4 x 0.45 x 0.3 um|periodic tile 1 x 1 um (lattice 1 um)|edges <= $edge um|dielectric:2|wavelengths $wavelengths nm|${res}x$res bins a hemisphere|coherence sigma 2 um|wave: facet integral|$(white 10)" \
    "$tmp/axicon.ply" "$sides" \
    -- --material dielectric:2 \
    -- --coherence 2um --integrator facet

step "done in $((SECONDS - start_all)) s; timings in $timings"
du -h "$out"/* | sed 's/^/  /' >&2

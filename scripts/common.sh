# Shared by the scripts in this folder: source it, don't run it.
# Installs missing Debian packages (quietly, idempotently) and configures and
# builds the project.

MICROSCATTER_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MICROSCATTER_JOBS="${MICROSCATTER_JOBS:-$(nproc)}"
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-${MICROSCATTER_ROOT}/build/pocl-cache}"

log() { printf '%s: %s\n' "$(basename "$0")" "$*" >&2; }
die() { log "error: $*"; exit 1; }

# Installs every package of scripts/packages.txt that is not installed yet.
# ensure_packages [LIST]: the Debian packages of LIST (default
# scripts/packages.txt), installed when missing.
ensure_packages() {
    local wanted missing=() list="${1:-${MICROSCATTER_ROOT}/scripts/packages.txt}"
    wanted=$(grep -v '^\s*#' "$list" | grep -v '^\s*$')
    for pkg in $wanted; do
        if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
            missing+=("$pkg")
        fi
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    if [ "$(id -u)" -ne 0 ]; then
        die "missing Debian packages: ${missing[*]}; run as root or: sudo apt-get install ${missing[*]}"
    fi
    log "installing ${#missing[@]} Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null || die "apt-get update failed"
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null \
        || die "apt-get install failed for: ${missing[*]}"
}

# configure_build DIR [cmake args...]
configure_build() {
    local dir="$1"; shift
    cmake -S "${MICROSCATTER_ROOT}" -B "$dir" "$@" >"$dir.configure.log" 2>&1 \
        || { cat "$dir.configure.log" >&2; die "configure failed (log: $dir.configure.log)"; }
}

# build DIR [targets...]
build() {
    local dir="$1"; shift
    local targets=()
    for t in "$@"; do targets+=(--target "$t"); done
    cmake --build "$dir" -j "${MICROSCATTER_JOBS}" "${targets[@]}" >"$dir.build.log" 2>&1 \
        || { tail -n 60 "$dir.build.log" >&2; die "build failed (log: $dir.build.log)"; }
}

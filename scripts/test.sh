#!/usr/bin/env bash
# Sets up (Debian packages), builds every library, tool and test in Release,
# runs the whole test suite, then builds again with AddressSanitizer and
# UndefinedBehaviorSanitizer and runs the fast tests there. Exits non-zero on
# any failure.
#
#   scripts/test.sh            everything
#   scripts/test.sh --no-asan  skip the sanitizer pass
#   MICROSCATTER_JOBS=N        parallel build jobs (default: nproc)
set -euo pipefail
source "$(dirname "$0")/common.sh"

asan=1
for arg in "$@"; do
    case "$arg" in
        --no-asan) asan=0 ;;
        -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) die "unknown argument '$arg' (allowed: --no-asan, --help)" ;;
    esac
done

ensure_packages
mkdir -p "${MICROSCATTER_ROOT}/build" "${POCL_CACHE_DIR}"

release="${MICROSCATTER_ROOT}/build/release"
log "building Release in ${release}"
configure_build "$release" -DCMAKE_BUILD_TYPE=Release -DMICROSCATTER_WERROR=ON
build "$release"
log "running the test suite"
ctest --test-dir "$release" -j "${MICROSCATTER_JOBS}" --output-on-failure --timeout 900 \
    || die "tests failed in ${release}"

if [ "$asan" -eq 1 ]; then
    asan_dir="${MICROSCATTER_ROOT}/build/asan"
    log "building with AddressSanitizer + UndefinedBehaviorSanitizer in ${asan_dir}"
    # -g1 (line tables, enough for the sanitizers' stack traces) instead of
    # RelWithDebInfo's -g: measured 25 % less compile time per file here.
    # No Python module here: an extension under ASan needs the runtime
    # LD_PRELOADed into the interpreter; the Release pass runs its tests.
    configure_build "$asan_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMICROSCATTER_SANITIZE=ON \
        -DMICROSCATTER_BUILD_BENCHMARKS=OFF -DMICROSCATTER_WERROR=ON -DMICROSCATTER_BUILD_PYTHON=OFF \
        "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
    build "$asan_dir"
    # Not the MPI test: OpenMPI's start-up allocations read as leaks there.
    log "running the fast tests under the sanitizers"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        ctest --test-dir "$asan_dir" -j "${MICROSCATTER_JOBS}" -LE 'slow|install|mpi' \
        --output-on-failure --timeout 900 || die "tests failed under the sanitizers"
fi
log "all tests passed"

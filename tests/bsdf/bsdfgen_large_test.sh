#!/usr/bin/env bash
# bsdfgen's large runs end to end: a run killed part way resumes to the
# uninterrupted result bit for bit (bsdfgen info --digest), a changed command
# line refuses to resume, --shard + merge equals one process, and (with MPI)
# mpirun -np 3 equals one process, also after SIGKILL of one rank and a resume.
# bsdfgen_large_test.sh BSDFGEN WORK_DIR [MPIEXEC]
set -euo pipefail
tool="$1"; work="$2"; mpiexec="${3:-}"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "bsdfgen_large_test: FAIL: $*" >&2; exit 1; }
digest() { "$tool" info --digest "$1" | sed -n 's/^result digest: //p'; }

# Eight incident directions of a dispersive dielectric, ~0.3 s each.
args=(--generate hemispheres --material dielectric:bk7 --theta-i 0,10,20,30,40,50,60,70
      --res 24 --mode GM --wavelengths 450,650)
"$tool" run "${args[@]}" --samples 1e6 --quiet -o whole.bsdf >/dev/null 2>whole.err ||
    fail "run: $(cat whole.err)"
want=$(digest whole.bsdf)
[ -n "$want" ] || fail "no digest"

if [ -n "$mpiexec" ]; then
    mpi=("$mpiexec" --allow-run-as-root --oversubscribe -np 3)
    "${mpi[@]}" "$tool" run "${args[@]}" --samples 1e6 -o mpi.bsdf >mpi.txt 2>mpi.err ||
        fail "mpirun: $(cat mpi.err)"
    [ "$(digest mpi.bsdf)" = "$want" ] || fail "3 MPI ranks differ from one process"
    grep -q "across 3 MPI ranks" mpi.err || fail "the log does not name the ranks"
    [ "$(grep -c '^theta_i' mpi.txt)" -eq 1 ] || fail "more than one rank printed the table"
    # SIGKILL of one rank: the job ends, finished directions stay, resume.
    "${mpi[@]}" "$tool" run "${args[@]}" --samples 2e6 -o mpikill.bsdf >/dev/null 2>mpikill.err &
    job=$!
    for _ in $(seq 200); do
        [ "$(ls mpikill.bsdf.partial/incident 2>/dev/null | grep -c '^0.*exr$')" -ge 2 ] && break
        sleep 0.1
    done
    victim=$(pgrep -f -n "$tool run") || fail "no rank to kill"
    kill -KILL "$victim"
    wait "$job" && fail "mpirun exited 0 after a rank was killed"
    n=$(ls mpikill.bsdf.partial/incident | grep -c '^0.*exr$' || true)
    [ "$n" -ge 2 ] && [ "$n" -lt 8 ] || fail "after killing a rank: $n of 8 directions on disk"
    "${mpi[@]}" "$tool" run "${args[@]}" --samples 2e6 --resume -o mpikill.bsdf >/dev/null \
        2>mpiresume.err || fail "mpirun --resume: $(cat mpiresume.err)"
    "$tool" run "${args[@]}" --samples 2e6 --quiet -o single4.bsdf >/dev/null 2>&1
    [ "$(digest mpikill.bsdf)" = "$(digest single4.bsdf)" ] ||
        fail "killed and resumed MPI run differs from one process"
    echo "bsdfgen_large_test: OK (MPI)"
    exit 0
fi

# Killed part way (SIGTERM): finished directions stay, the old result too.
cp whole.bsdf killed.bsdf
"$tool" run "${args[@]}" --samples 1e6 -o killed.bsdf >/dev/null 2>killed.err &
pid=$!
for _ in $(seq 100); do
    [ "$(ls killed.bsdf.partial/incident 2>/dev/null | grep -c '^0.*exr$')" -ge 2 ] && break
    sleep 0.1
done
kill -TERM "$pid"; wait "$pid" && fail "the killed run exited 0"
n=$(ls killed.bsdf.partial/incident | grep -c '^0.*exr$')
[ "$n" -ge 2 ] && [ "$n" -lt 8 ] || fail "after the kill $n of 8 directions on disk"
[ "$(digest killed.bsdf)" = "$want" ] || fail "the kill damaged the existing result"
"$tool" info killed.bsdf.partial | grep -q "unfinished" || fail "info on the partial folder"
# Without --resume, or with another option, it refuses before work, exit 1.
set +e
"$tool" run "${args[@]}" --samples 1e6 --quiet -o killed.bsdf >/dev/null 2>refuse.err; rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "add --resume" refuse.err || fail "no refusal: $rc $(cat refuse.err)"
set +e
"$tool" run "${args[@]}" --samples 2e6 --resume --quiet -o killed.bsdf >/dev/null 2>changed.err
rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q -- "--samples: 2000000 here, 1000000 in" changed.err ||
    fail "a changed command line resumed: $rc $(cat changed.err)"
"$tool" run "${args[@]}" --samples 1e6 --resume -o killed.bsdf >/dev/null 2>resume.err ||
    fail "resume: $(cat resume.err)"
grep -q "computing the other $((8 - n))" resume.err || fail "resume: $(grep resume: resume.err)"
[ ! -e killed.bsdf.partial ] || fail "the partial folder is left behind"
[ "$(digest killed.bsdf)" = "$want" ] || fail "resumed result differs from the uninterrupted one"

# Shards on "three machines", merged.
for k in 1 2 3; do
    "$tool" run "${args[@]}" --samples 1e6 --shard $k/3 --quiet -o part$k.bsdf >/dev/null 2>&1 ||
        fail "shard $k"
done
"$tool" info part2.bsdf | grep -q "shard 2/3: 3 of its 3" || fail "info on a shard"
"$tool" merge part1.bsdf part2.bsdf part3.bsdf -o merged.bsdf 2>/dev/null || fail "merge"
[ "$(digest merged.bsdf)" = "$want" ] || fail "merged shards differ from one process"
"$tool" merge part1.bsdf part3.bsdf -o bad.bsdf 2>merge.err && fail "merged two of three shards"
grep -q "missing: 1, 4, 7" merge.err || fail "merge refusal: $(cat merge.err)"
"$tool" run "${args[@]}" --samples 5e5 --shard 2/3 --quiet -o other2.bsdf >/dev/null 2>&1
"$tool" merge part1.bsdf other2.bsdf part3.bsdf -o bad.bsdf 2>merge.err &&
    fail "merged shards of different runs"
grep -q -- "--samples" merge.err || fail "merge refusal: $(cat merge.err)"
[ ! -e bad.bsdf ] && [ ! -e bad.bsdf.partial ] || fail "a refused merge left files"
# The folder layout reads as the file does.
"$tool" merge part1.bsdf part2.bsdf part3.bsdf --layout folder -o folder.bsdf 2>/dev/null
[ -d folder.bsdf ] && [ "$(digest folder.bsdf)" = "$want" ] || fail "folder layout"
"$tool" slice folder.bsdf --theta-i 30 -o folder.png 2>/dev/null || fail "slice of a folder"

echo "bsdfgen_large_test: OK"

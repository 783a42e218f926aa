#!/usr/bin/env bash
# mpi.sh SGRT MPIEXEC [WORKDIR] — sgrt render under mpirun (host/mpi/,
# docs/mpi.md), run by CTest when sgrt is built with MPI.
#   - path tracing on 2 and 3 ranks (an uneven last round) is bit-identical
#     to one process with the same spp, --pass-spp and seed, EXR and PNG; so
#     is raycast on 2 and 3 ranks (tiles cut by the image edge);
#   - --error-log on 2 ranks: one row per round, the columns ranks and
#     wall_s; --checkpoint writes while rendering and leaves the final image
#     as without it;
#   - SIGUSR1 to one rank: every rank stops after its round, the image of
#     what accumulated is written, exit 130; Ctrl-C on mpirun: nothing is
#     written and no staging file is left;
#   - faults on one rank of two (a refused option, render options that
#     differ from rank 0's, an unreadable scene, an allocation that fails, a
#     kernel launch that fails mid-render, the rank killed): mpirun exits
#     non-zero within the time limit, rank 0 names the failing rank and the
#     cause, and no output file (nor a staging file) is left.
set -uo pipefail
SGRT=${1:?usage: mpi.sh SGRT MPIEXEC [WORKDIR]}
MPIEXEC=${2:?usage: mpi.sh SGRT MPIEXEC [WORKDIR]}
# shellcheck source=../support/need-device.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/need-device.sh"
sgrt_need_device "$SGRT"
WORK=${3:-$(mktemp -d "${TMPDIR:-/tmp}/sgrt-mpi.XXXXXX")}
rm -rf "$WORK"
mkdir -p "$WORK"
unset SGRT_FAULT
MPI=("$MPIEXEC")
if "$MPIEXEC" --version 2>&1 | grep -q "Open MPI"; then
    MPI+=(--oversubscribe)
    [ "$(id -u)" = 0 ] && MPI+=(--allow-run-as-root)
fi
# Under the sanitizers (.ci/run exports LSAN_OPTIONS): Open MPI's own
# allocations are not ours to report (.ci/lsan-mpi.supp joins the given
# suppressions; the ranks inherit the environment of mpirun).
if [ -n "${LSAN_OPTIONS:-}" ]; then
    supp=$(echo "$LSAN_OPTIONS" | tr ':' '\n' | sed -n 's/^suppressions=//p' | head -1)
    { [ -n "$supp" ] && cat "$supp"; cat "$(dirname "${BASH_SOURCE[0]}")/../../.ci/lsan-mpi.supp"; } >"$WORK/lsan.supp"
    LSAN_OPTIONS="$(echo "$LSAN_OPTIONS" | tr ':' '\n' | grep -v '^suppressions=' | paste -sd:)"
    export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$WORK/lsan.supp:fast_unwind_on_malloc=0"
    export OMPI_MCA_mca_base_component_disable_dlclose=1
fi
LIMIT=${SGRT_MPI_TEST_LIMIT:-60} # seconds for one mpirun; a hang fails
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }
PT="--builtin cornell --width 48 --height 32 --mode pathtrace --bounces 3"
mpi() { timeout "$LIMIT" "${MPI[@]}" "$@"; }
# The sgrt processes below PID (the ranks of an mpirun started there).
ranks_of() {
    local p
    for p in $(pgrep -P "$1"); do
        [ "$(cat "/proc/$p/comm" 2>/dev/null)" = sgrt ] && echo "$p"
        ranks_of "$p"
    done
}
# A tiny mesh for the scene-file faults (a bare mesh: framing camera).
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$WORK/tri.obj"

# ---- equal to one process ------------------------------------------------------
same() { # NAME RANKS ARGS...: one process, then RANKS ranks, EXR and PNG compared byte for byte
    local name=$1 n=$2
    shift 2
    "$SGRT" render "$@" -o "$WORK/$name-1.exr" 2>"$WORK/$name-1.log" || { fail "$name: one process"; return; }
    if ! mpi -n "$n" "$SGRT" render "$@" -o "$WORK/$name-$n.exr" >"$WORK/$name-$n.log" 2>&1; then
        fail "$name: $n ranks exited non-zero"; cat "$WORK/$name-$n.log"; return
    fi
    if cmp -s "$WORK/$name-1.exr" "$WORK/$name-$n.exr" && cmp -s "$WORK/$name-1.png" "$WORK/$name-$n.png"; then
        ok "$name: $n ranks bit-identical to one process"
    else
        fail "$name: $n ranks differ from one process"
    fi
}
same pt2 2 $PT --spp 6 --pass-spp 2 --seed 7
same pt3 3 $PT --spp 7 --pass-spp 2 --seed 7
same rc2 2 --builtin cornell --width 70 --height 45
same rc3 3 --builtin cornell --width 70 --height 45
grep -q "rank 0: passes" "$WORK/pt3-3.log" && grep -q "4 passes of 2 spp in 2 rounds" "$WORK/pt3-3.log" \
    && ok "pt3: 4 passes in 2 rounds reported" || fail "pt3: no pass figures: $(cat "$WORK/pt3-3.log")"
[ "$(grep -c "sgrt: wrote" "$WORK/pt2-2.log")" = 1 ] && ok "pt2: one rank writes" || fail "pt2: not one writer"

# ---- error log, checkpoints -----------------------------------------------------
"$SGRT" render $PT --spp 4 --seed 1000003 -o "$WORK/ref.exr" 2>/dev/null || fail "reference"
if mpi -n 2 "$SGRT" render $PT --spp 6 --reference "$WORK/ref.exr" --error-log "$WORK/log.csv" \
        -o "$WORK/log.exr" >"$WORK/log.log" 2>&1; then
    head -1 "$WORK/log.csv" | grep -qx "pass,spp,elapsed_s,kernel_s,rmse,rel_mse,ranks,wall_s" \
        && ok "error log header" || fail "error log header: $(head -1 "$WORK/log.csv")"
    rows=$(tail -n +2 "$WORK/log.csv" | awk -F, '$7 == 2 && $8 >= $3 && $6 > 0' | wc -l)
    [ "$rows" = 3 ] && ok "error log: 3 rounds of 2 passes, ranks 2" || fail "error log rows: $(cat "$WORK/log.csv")"
    tail -1 "$WORK/log.csv" | grep -q "^6,6," && ok "error log: last row at 6 spp" || fail "error log last row"
else
    fail "error log run"; cat "$WORK/log.log"
fi
if mpi -n 2 "$SGRT" render $PT --spp 6 --pass-spp 2 --seed 7 --checkpoint 0.000001 -o "$WORK/ck.exr" \
        >"$WORK/ck.log" 2>&1 && grep -q "checkpoint: 4 of 6 spp" "$WORK/ck.log" && cmp -s "$WORK/ck.exr" "$WORK/pt2-1.exr"; then
    ok "checkpoints written, final image as without them"
else
    fail "checkpoints"; cat "$WORK/ck.log"
fi

# ---- SIGUSR1 to one rank: stop, write what accumulated, exit 130 --------------------
# Rank 0 writes a checkpoint after every round; the signal goes to the other
# rank once the first one is there.
mpi -n 2 "$SGRT" render $PT --spp 100000 --checkpoint 0.000001 -o "$WORK/stop.exr" >"$WORK/stop.log" 2>&1 &
job=$!
for _ in $(seq 1 $((LIMIT * 10))); do [ -e "$WORK/stop.exr" ] && break; sleep 0.1; done
ranks=$(ranks_of $job | tr '\n' ' ')
victim=$(echo "$ranks" | awk '{print $NF}')
[ -n "$victim" ] && kill -USR1 "$victim"
wait $job
rc=$?
if [ "$rc" = 130 ] && grep -q "interrupted: writing the" "$WORK/stop.log" && [ -s "$WORK/stop.png" ]; then
    ok "SIGUSR1 to one rank: every rank stopped, image written, exit 130"
else
    fail "SIGUSR1 to one rank (ranks '$ranks'): exit $rc"; tail -5 "$WORK/stop.log"
fi

# ---- Ctrl-C on mpirun (SIGINT to it): it ends the ranks (SIGTERM); nothing is
# written, and rank 0's staging files (the error log's from the start) are removed.
mpi -n 2 "$SGRT" render $PT --spp 100000 --reference "$WORK/ref.exr" --error-log "$WORK/int.csv" \
    -o "$WORK/int.exr" >"$WORK/interrupt.log" 2>&1 &
job=$!
for _ in $(seq 1 $((LIMIT * 10))); do [ -n "$(ls "$WORK" | grep "^int\.csv\.stage-")" ] && break; sleep 0.1; done
sleep 1
launcher=$(pgrep -P "$(pgrep -n -P $job)" | head -1) # job: subshell; its child: timeout; then mpirun
[ -n "$launcher" ] && kill -INT "$launcher"
wait $job
rc=$?
left=$(ls "$WORK" | grep -E "^int\." | tr '\n' ' ')
if [ -n "$launcher" ] && [ "$rc" != 0 ] && [ "$rc" != 124 ] && [ -z "$left" ]; then
    ok "Ctrl-C on mpirun: exit $rc, nothing written, no staging file"
else
    fail "Ctrl-C on mpirun: exit $rc, left '$left'"; tail -5 "$WORK/interrupt.log"
fi

# ---- faults on one rank of two ----------------------------------------------------
fault() { # NAME NEEDLE RANK0-ARGS RANK1-COMMAND...: rank 0 renders RANK0-ARGS, rank 1 runs the command
    local name=$1 needle=$2 args0=$3
    shift 3
    local out="$WORK/$name.exr" t0 t1 rc
    t0=$(date +%s)
    # shellcheck disable=SC2086
    mpi -n 1 "$SGRT" render $args0 -o "$out" : -n 1 "$@" -o "$out" >"$WORK/$name.log" 2>&1
    rc=$?
    t1=$(date +%s)
    local left
    left=$(ls "$WORK" | grep -E "^$name\.(exr|png)" | tr '\n' ' ')
    if [ "$rc" = 0 ] || [ "$rc" = 124 ]; then
        fail "$name: exit $rc"; cat "$WORK/$name.log"
    elif [ -n "$left" ]; then
        fail "$name: left $left"
    elif ! grep -q "$needle" "$WORK/$name.log"; then
        fail "$name: no '$needle' in:"; cat "$WORK/$name.log"
    else
        ok "$name: exit $rc in $((t1 - t0)) s, no output, '$needle'"
    fi
}
fault bad-option "rank 1 of 2 (.*) failed: the command line: an option was refused" "$PT --spp 4" \
    "$SGRT" render $PT --spp x
fault options-differ "rank 1 of 2 (.*) failed: the command line: its render options" "$PT --spp 4" \
    "$SGRT" render $PT --spp 4 --seed 9
fault scene "rank 1 of 2 (.*) failed: loading the scene: .*nope.obj" \
    "$WORK/tri.obj --width 16 --height 16 --mode pathtrace --spp 2" \
    "$SGRT" render "$WORK/nope.obj" --width 16 --height 16 --mode pathtrace --spp 2
fault memory "rank 1 of 2 (.*) failed: .*cannot allocate" "$PT --spp 4" \
    env SGRT_FAULT=alloc:3 "$SGRT" render $PT --spp 4
fault launch "rank 1 of 2 (.*) failed: pass 4 (samples 3 to 3): .*CL_OUT_OF_RESOURCES" "$PT --spp 4" \
    env SGRT_FAULT=cl-launch:3 "$SGRT" render $PT --spp 4
fault raycast-launch "rank 1 of 2 (.*) failed: raycasting its .* tiles" "--builtin cornell --width 48 --height 32" \
    env SGRT_FAULT=cl-launch:1 "$SGRT" render --builtin cornell --width 48 --height 32

# The rank killed mid-render (2 s after both ranks are up): mpirun ends the job.
mpi -n 2 "$SGRT" render $PT --spp 100000 -o "$WORK/killed.exr" >"$WORK/killed.log" 2>&1 &
job=$!
ranks=""
for _ in $(seq 1 $((LIMIT * 10))); do
    ranks=$(ranks_of $job | tr '\n' ' ')
    [ "$(echo "$ranks" | wc -w)" = 2 ] && break
    sleep 0.1
done
sleep 2
victim=$(echo "$ranks" | awk '{print $NF}')
t0=$(date +%s)
[ -n "$victim" ] && kill -KILL "$victim"
wait $job
rc=$?
t1=$(date +%s)
left=$(ls "$WORK" | grep -E "^killed\.(exr|png)" | tr '\n' ' ')
if [ -n "$victim" ] && [ "$rc" != 0 ] && [ "$rc" != 124 ] && [ -z "$left" ]; then
    ok "rank killed: exit $rc $((t1 - t0)) s after the kill, no output"
else
    fail "rank killed (ranks '$ranks'): exit $rc, left '$left'"; tail -5 "$WORK/killed.log"
fi

# A sanitizer report in any run (fault cases included, where any non-zero exit passed above).
reports=$(grep -l -E "ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:" "$WORK"/*.log 2>/dev/null | tr '\n' ' ')
[ -z "$reports" ] && ok "no sanitizer report" || fail "sanitizer reports in $reports"
stages=$(ls "$WORK" | grep -c "\.stage-" || true)
[ "$stages" = 0 ] && ok "no staging file left" || fail "staging files left: $(ls "$WORK" | grep "\.stage-")"
echo "$fails failure(s)"
[ "$fails" = 0 ]

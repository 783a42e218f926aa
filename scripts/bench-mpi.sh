#!/usr/bin/env bash
# scripts/bench-mpi.sh [--rounds N] [--sections 1,2,3] — sgrt render on 1 rank against 2 ranks
# under mpirun, one PoCL thread per rank (POCL_MAX_PTHREAD_COUNT=1, threads
# not pinned: POCL_AFFINITY=1 would put both ranks' one thread on core 0),
# on the machine's cores (docs/mpi.md "Measured"):
#   1. time to the same spp, cornell (built-in) and dabrovic-sponza at
#      512x384, rounds alternating the rank counts (median of the rounds);
#   2. error against time to relative MSE 0.01: a reference per scene
#      (2 ranks, seed 1000003), then error logs of 1 and 2 ranks (seed 1,
#      one pass per sample), time to 0.01 by scripts/error_plot.py;
#   3. merge against pass at 1024x768, 2 ranks: rank 0's pass time, its wait
#      for the other rank, the transfer and additions, bytes per merge.
# Writes out/mpi/ (logs, CSVs, summary.txt). Environment: SGRT (build/sgrt),
# MPIEXEC (mpirun), SGRT_CACHE_DIR; SPP_SAME (16 cornell, 8 sponza),
# CURVE_SPP (32), REF_SPP_CORNELL (256), REF_SPP_SPONZA (128).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SGRT=${SGRT:-$root/build/sgrt}
MPIEXEC=${MPIEXEC:-mpirun}
OUT=${OUT:-$root/out/mpi}
ROUNDS=3
SECTIONS=1,2,3
while [ $# -gt 0 ]; do
    case "$1" in
    --rounds) ROUNDS=$2; shift 2 ;;
    --sections) SECTIONS=$2; shift 2 ;;
    *) echo "usage: bench-mpi.sh [--rounds N] [--sections 1,2,3]" >&2; exit 2 ;;
    esac
done
mkdir -p "$OUT"
MPI=("$MPIEXEC")
if "$MPIEXEC" --version 2>&1 | grep -q "Open MPI"; then
    MPI+=(--oversubscribe -x POCL_MAX_PTHREAD_COUNT -x POCL_AFFINITY)
    [ "$(id -u)" = 0 ] && MPI+=(--allow-run-as-root)
fi
export POCL_MAX_PTHREAD_COUNT=1 POCL_AFFINITY=0
SPONZA="$root/scenes/dabrovic-sponza.json"
declare -A SCENE=([cornell]="--builtin cornell" [dabrovic-sponza]="$SPONZA")
declare -A SAME=([cornell]=${SPP_SAME_CORNELL:-16} [dabrovic-sponza]=${SPP_SAME_SPONZA:-8})
declare -A REF=([cornell]=${REF_SPP_CORNELL:-256} [dabrovic-sponza]=${REF_SPP_SPONZA:-128})
CURVE_SPP=${CURVE_SPP:-32}
summary="$OUT/summary.txt"
say() { echo "$*" | tee -a "$summary"; }
: >"$summary"
say "bench-mpi.sh $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
say "device: $("$SGRT" info --devices 2>&1 | head -1)"
say "POCL_MAX_PTHREAD_COUNT=1 per rank, POCL_AFFINITY=0; $("$MPIEXEC" --version 2>&1 | head -1)"

# render N NAME ARGS...: one mpirun; prints "loop_s wall_s" (loop: rank 0's
# passes, waits and merges; wall: the whole mpirun, start-up included).
render() {
    local n=$1 name=$2
    shift 2
    local t0 t1
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086
    "${MPI[@]}" -n "$n" "$SGRT" render "$@" >"$OUT/$name.log" 2>&1 || { cat "$OUT/$name.log" >&2; exit 1; }
    t1=$(date +%s.%N)
    local line
    line=$(grep "rank 0: passes" "$OUT/$name.log")
    echo "$line" | awk -v w="$(echo "$t1 - $t0" | bc)" '{
        for (i = 1; i <= NF; ++i) { if ($i == "passes" && $(i+1) + 0 == $(i+1)) p = $(i+1); if ($i == "ranks") q = $(i+1);
            if ($i == "merges") m = $(i+1) }
        sub(/s,$/, "", q); printf "%.3f %.3f\n", p + q + m, w }'
}
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

want() { case ",$SECTIONS," in *",$1,"*) return 0 ;; *) return 1 ;; esac; }

if want 1; then
say ""
say "== 1. time to the same spp, 512x384 ($ROUNDS rounds, alternating)"
for s in cornell dabrovic-sponza; do
    : >"$OUT/same-$s-1.txt"
    : >"$OUT/same-$s-2.txt"
done
for r in $(seq 1 "$ROUNDS"); do
    order="1 2"
    [ $((r % 2)) = 0 ] && order="2 1"
    for s in cornell dabrovic-sponza; do
        for n in $order; do
            # shellcheck disable=SC2086
            render "$n" "same-$s-$n-r$r" ${SCENE[$s]} --width 512 --height 384 --mode pathtrace --spp "${SAME[$s]}" \
                -o "$OUT/same-$s-$n.exr" >>"$OUT/same-$s-$n.txt"
        done
    done
done
for s in cornell dabrovic-sponza; do
    l1=$(cut -d' ' -f1 "$OUT/same-$s-1.txt" | median) l2=$(cut -d' ' -f1 "$OUT/same-$s-2.txt" | median)
    w1=$(cut -d' ' -f2 "$OUT/same-$s-1.txt" | median) w2=$(cut -d' ' -f2 "$OUT/same-$s-2.txt" | median)
    same=$(cmp -s "$OUT/same-$s-1.exr" "$OUT/same-$s-2.exr" && echo "bit-identical" || echo "DIFFERENT")
    say "$s ${SAME[$s]} spp: render loop 1 rank $l1 s, 2 ranks $l2 s, speedup $(echo "scale=3; $l1 / $l2" | bc);" \
        "whole mpirun $w1 s / $w2 s, speedup $(echo "scale=3; $w1 / $w2" | bc); images $same" \
        "(runs: 1 rank $(cut -d' ' -f1 "$OUT/same-$s-1.txt" | tr '\n' ' ')/ 2 ranks $(cut -d' ' -f1 "$OUT/same-$s-2.txt" | tr '\n' ' '))"
done

fi

if want 2; then
say ""
say "== 2. time to relative MSE 0.01, 512x384, $CURVE_SPP spp, one pass per sample"
for s in cornell dabrovic-sponza; do
    ref="$OUT/ref-$s-${REF[$s]}spp.exr"
    if [ ! -e "$ref" ]; then
        # shellcheck disable=SC2086
        render 2 "ref-$s" ${SCENE[$s]} --width 512 --height 384 --mode pathtrace --spp "${REF[$s]}" --pass-spp 4 \
            --seed 1000003 -o "$ref" >/dev/null
    fi
    for n in 1 2; do
        # shellcheck disable=SC2086
        render "$n" "curve-$s-$n" ${SCENE[$s]} --width 512 --height 384 --mode pathtrace --spp "$CURVE_SPP" --seed 1 \
            --reference "$ref" --error-log "$OUT/curve-$s-$n.csv" -o "$OUT/curve-$s-$n.exr" >/dev/null
    done
    say "$s (reference ${REF[$s]} spp), last rows (pass,spp,elapsed_s,kernel_s,rmse,rel_mse,ranks,wall_s):"
    say "  1 rank:  $(tail -1 "$OUT/curve-$s-1.csv")"
    say "  2 ranks: $(tail -1 "$OUT/curve-$s-2.csv")"
    python3 "$root/scripts/error_plot.py" --target 0.01 -o "$OUT/curve-$s.png" \
        "1-rank=$OUT/curve-$s-1.csv" "2-ranks=$OUT/curve-$s-2.csv" 2>&1 | tee -a "$summary" || true
done

fi

if want 3; then
say ""
say "== 3. merge against pass, 1024x768, 2 ranks, 4 passes of 1 spp"
for s in cornell dabrovic-sponza; do
    # shellcheck disable=SC2086
    render 2 "merge-$s" ${SCENE[$s]} --width 1024 --height 768 --mode pathtrace --spp 4 -o "$OUT/merge-$s.exr" \
        >/dev/null
    say "$s: $(grep "rank 0: passes" "$OUT/merge-$s.log" | sed 's/^sgrt: //')"
done
fi

#!/usr/bin/env bash
# scripts/bench-scaling.sh — how each structure's costs grow with the
# triangle count (the scaling study of docs/design.md §6): the Stanford dragon subdivided at load
# time (`--subdivide N`: every triangle into N*N, so 871k, 3.5M and 7.8M
# triangles for N = 1, 2, 3; the seed's Dragon had 7.9M), and for each
# structure the construction time, the memory and the per-ray time of
# primary (coherent) and diffuse (incoherent) rays. Writes docs/scaling.md,
# docs/scaling.json and docs/plots/scaling-*.png; raw records in out/scaling/.
#
#   scripts/bench-scaling.sh           N = 1 2 3, 512x384 rays, 3 runs, 3 builds (N = 3: 1 build)
#   scripts/bench-scaling.sh --quick   head scene, N = 1 2, 128x96, 1 run, 1 build (pipeline check)
#   extra arguments go to every `sgrt bench` call (e.g. --device 1)
#   SGRT_BENCH_ACCELS    structures (default: every one `sgrt info --accels` lists but brute)
#   SGRT_SCALING_SCENE   scene name in scenes/ (default stanford-dragon)
#   SGRT_SCALING_LEVELS  subdivision levels (default "1 2 3")
set -euo pipefail
quick=0
if [ "${1:-}" = "--quick" ]; then quick=1; shift; fi
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_need_matplotlib
sgrt_build --target sgrt_cli
sgrt="$SGRT_BUILD_DIR/sgrt"
accels="${SGRT_BENCH_ACCELS:-$("$sgrt" info --accels | grep -v '^brute$' | paste -sd, -)}"
scene="${SGRT_SCALING_SCENE:-stanford-dragon}"
levels="${SGRT_SCALING_LEVELS:-1 2 3}"
size=(--width 512 --height 384)
out="$SGRT_ROOT/out/scaling"
docs="$SGRT_ROOT/docs"
if [ "$quick" = 1 ]; then
    scene="${SGRT_SCALING_SCENE:-head}"; levels="${SGRT_SCALING_LEVELS:-1 2}"; size=(--width 128 --height 96)
    out="$SGRT_ROOT/out/scaling-quick"; docs="$out/docs"
fi
rm -rf "$out"; mkdir -p "$out" "$docs/plots"
start=$(date +%s)
for n in $levels; do
    if [ "$quick" = 1 ]; then reps=(--runs 1 --warmup 1 --builds 1)
    elif [ "$n" -ge 3 ]; then reps=(--runs 3 --warmup 1 --builds 1)
    else reps=(--runs 3 --warmup 1 --builds 3); fi
    echo "bench-scaling: $scene --subdivide $n ($accels)" >&2
    # --check 64: the oracle is brute force in double over every triangle
    # (once per ray set); a wrong structure still gets no figure.
    "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --subdivide "$n" --accel "$accels" --mode primary,diffuse \
        "${size[@]}" "${reps[@]}" --check 64 --json "$out/$scene-x$n.json" "$@" | tee "$out/$scene-x$n.txt"
done
elapsed=$(( $(date +%s) - start ))
/usr/bin/python3 "$SGRT_ROOT/scripts/scaling.py" "$out" "$docs" "$scene" "$elapsed" "$quick"
echo "bench-scaling: ${elapsed} s; wrote $docs/scaling.md" >&2

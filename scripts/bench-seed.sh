#!/usr/bin/env bash
# scripts/bench-seed.sh — the study's tables (seed appendices I-VIII) for
# every scene of ../shared/scenes, written to docs/results.md, with the JSON
# beside it (docs/results.json) and plots in docs/plots/.
#
#   scripts/bench-seed.sh            full protocol: 1024x768, 3 rounds of 3 runs, 3 builds (20 min here)
#   scripts/bench-seed.sh --quick    256x192, 1 round of 3 runs, 1 build, no dragon (< 5 min)
#   scripts/bench-seed.sh --rounds N time every scene N times (default 3, --quick 1): each
#                                    round runs every scene and, per scene, the structures one
#                                    after another; results.py takes the median of the rounds'
#                                    medians, so that a burst of load on a shared machine moves one
#                                    round of one structure, not a figure (docs/decisions.md, "Benchmark
#                                    protocol"). Builds, counters and path tracing: round 1 only.
#   scripts/bench-seed.sh --append   keep earlier records (with SGRT_BENCH_ACCELS=lsg,lsg-sah, say,
#                                    to add structures to an earlier run)
#   extra arguments after the flags go to every `sgrt bench` call (e.g. --device 1)
#   SGRT_BENCH_ACCELS  comma-separated structures (default: every one `sgrt info --accels` lists)
#   SGRT_BENCH_PAIRS   processes per scene of the paired BVH-Embree comparison at the end (default 12,
#                      --quick 2; 0: none; only when both bvh and embree are benchmarked)
#
# Raw records go to out/bench/<scene>.json; scripts/results.py turns them
# into the tables. Run scripts/test.sh first on a fresh clone (or let this
# script build: it sources scripts/setup.sh).
set -euo pipefail
quick=0 append=0 rounds=
while [ $# -gt 0 ]; do
    case "$1" in
        --quick) quick=1; shift ;;
        --append) append=1; shift ;;
        --rounds)
            [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench-seed.sh: --rounds needs a positive count, not '${2:-}'" >&2; exit 2; }
            rounds=$2; shift 2 ;;
        *) break ;;
    esac
done
pairs=${SGRT_BENCH_PAIRS:-12}; [ "$quick" = 1 ] && pairs=${SGRT_BENCH_PAIRS:-2}
[[ "$pairs" =~ ^[0-9]+$ ]] || { echo "bench-seed.sh: SGRT_BENCH_PAIRS must be a count, not '$pairs'" >&2; exit 2; }
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
# PoCL's worker threads pinned to cores unless the caller says otherwise:
# unpinned, one timed run in about thirteen took twice its time (docs/experiments.md,
# "Benchmark protocol: PoCL's threads pinned").
export POCL_AFFINITY="${POCL_AFFINITY:-1}"
sgrt_need_matplotlib
sgrt_build --target sgrt_cli
sgrt="$SGRT_BUILD_DIR/sgrt"
out="$SGRT_ROOT/out/bench"
mkdir -p "$out"
[ "$append" = 1 ] || rm -rf "$out"/*.json "$out"/*.txt "$out/paired"
accels="${SGRT_BENCH_ACCELS:-$("$sgrt" info --accels | sed 's/ (default)$//' | grep -v '^brute$' | paste -sd, -)}"
tag=$(echo "$accels" | tr ',' '-')
if [ "$quick" = 1 ]; then
    size=(--width 256 --height 192); timing=(--runs 3 --warmup 1 --check 128); builds=1
    rounds=${rounds:-1}
else
    size=(); timing=(--runs 3 --warmup 1 --check 256); builds=3
    rounds=${rounds:-3}
fi
modes=raycast,primary,shadow,diffuse
# Path tracing (trav2: 4 spp, 4 bounces) is timed once per structure at a
# reduced size to stay inside the time budget; the table says which size.
pt_size=(--width 512 --height 384)
start=$(date +%s)
scenes=(head crytek-sponza dabrovic-sponza sibenik stanford-dragon)
[ "$quick" = 1 ] && scenes=(head crytek-sponza dabrovic-sponza sibenik)
dev_accels=$(echo "$accels" | sed -e 's/,embree//' -e 's/^embree,//' -e 's/^embree$//')
for scene in "${scenes[@]}"; do
    echo "bench-seed: $scene ($accels), round 1 of $rounds" >&2
    # Timed modes, and the counters of appendices VI and VII (--stats: an
    # extra untimed statistics build per ray set). With --quick, path tracing
    # runs here too at the reduced size.
    m=$modes; [ "$quick" = 1 ] && m="$modes,pathtrace"
    "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$accels" --mode "$m" --stats "${size[@]}" \
        "${timing[@]}" --builds "$builds" --json "$out/$scene.$tag.json" "$@" | tee "$out/$scene.$tag.txt"
    if [ "$quick" = 0 ] && [ -n "$dev_accels" ]; then
        "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$dev_accels" --mode pathtrace --spp 4 --bounces 4 \
            "${pt_size[@]}" --runs 1 --warmup 0 --builds 1 --json "$out/$scene.$tag.pt.json" "$@" \
            | tee -a "$out/$scene.$tag.txt"
    fi
done
# Rounds 2..N: the timed modes again (one build, no counters), every scene
# in turn, so that the rounds of one scene lie minutes apart.
for ((k = 2; k <= rounds; k++)); do
    for scene in "${scenes[@]}"; do
        echo "bench-seed: $scene ($accels), round $k of $rounds" >&2
        "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$accels" --mode "$modes" "${size[@]}" \
            "${timing[@]}" --builds 1 --json "$out/$scene.$tag.r$k.json" "$@" \
            | tee -a "$out/$scene.$tag.txt"
    done
done
# BVH against Embree, paired (the baselines' targets: packets at least
# Embree's packet16, single rays at least 0.67 of Embree's on primary and 0.5
# on diffuse rays): both timed in one process,
# seconds apart, so that the machine's drift between a round's structures
# (up to a minute apart above) cancels in each process's ratio; every scene
# in turn, SGRT_BENCH_PAIRS processes per scene (default 12, --quick 2;
# docs/experiments.md "BVH pair records grouped and aligned": the dragon's paired median of one build ranged from 0.962
# to 1.074 over the sixteenth session's runs of 6 and 12 processes).
if echo ",$accels," | grep -q ",bvh," && echo ",$accels," | grep -q ",embree,"; then
    mkdir -p "$out/paired"
    for ((k = 1; k <= pairs; k++)); do
        for scene in "${scenes[@]}"; do
            echo "bench-seed: $scene (bvh,embree paired), $k of $pairs" >&2
            "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel bvh,embree --mode primary,diffuse --kernel both \
                "${size[@]}" --runs 5 --warmup 1 --check 64 --builds 1 --json "$out/paired/$scene.p$k.json" "$@" \
                > /dev/null
        done
    done
fi
# Appendix VIII: SG (uniform) memory against depth.
depth_scenes=(head crytek-sponza sibenik stanford-dragon)
[ "$quick" = 1 ] && depth_scenes=(head sibenik)
if echo ",$accels," | grep -q ",sg,"; then
    rm -f "$out/depth.txt"
    for scene in "${depth_scenes[@]}"; do
        for d in 4 11 18; do
            # A depth whose tree cannot be built within limits is recorded as refused.
            # At most 120 s per build: a deeper tree that takes longer is recorded as not measured.
            if r=$(timeout 120 "$sgrt" info "$SGRT_ROOT/scenes/$scene.json" --accel sg --depth "$d" 2>&1); then
                echo "$r" | awk -v s="$scene" -v d="$d" '/^memory/ {print s, d, $2}' >> "$out/depth.txt"
            else
                why=$(echo "$r" | tail -1 | tr -d '\n'); [ -z "$why" ] && why="not built within 120 s"
                echo "$scene $d refused: $why" >> "$out/depth.txt"
            fi
        done
    done
fi
"$sgrt" info --devices > "$out/devices.txt" 2>&1 || true
echo "bench-seed: measured in $(( $(date +%s) - start )) s" >&2
/usr/bin/python3 "$SGRT_ROOT/scripts/results.py" --in "$out" --out "$SGRT_ROOT/docs" $([ "$quick" = 1 ] && echo --quick)

#!/usr/bin/env bash
# scripts/bench-ab.sh — compare builds of sgrt on the same rays, alternating
# them so that the shared machine's drift hurts every build alike.
#
#   scripts/bench-ab.sh [options] BUILD_DIR_A BUILD_DIR_B [BUILD_DIR ...]
#     --rounds N     rounds; each runs every build once per scene (default 3)
#     --scenes LIST  comma-separated scenes of scenes/ (default sibenik,stanford-dragon)
#     --accel LIST   structures (default sg-sah,lsg-sah,bvh,kd)
#     --kernel K     single or packet (default single)
#     --mode M       sgrt bench mode (default primary)
#
# Per build, scene and structure it prints the minimum over all timed runs
# (rounds x 5 repetitions of `sgrt bench`), the estimate least hurt by other
# load, and the median of the rounds' medians. Builds are directories with
# an `sgrt` binary (a worktree's build, or a copy of one).
set -euo pipefail
# PoCL's worker threads pinned to cores unless the caller says otherwise:
# unpinned, one timed run in about thirteen took twice its time (docs/experiments.md,
# "Benchmark protocol: PoCL's threads pinned").
export POCL_AFFINITY="${POCL_AFFINITY:-1}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds=3 scenes=sibenik,stanford-dragon accels=sg-sah,lsg-sah,bvh,kd kernel=single mode=primary
builds=()
while [ $# -gt 0 ]; do
    case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --scenes) scenes="$2"; shift 2 ;;
    --accel) accels="$2"; shift 2 ;;
    --kernel) kernel="$2"; shift 2 ;;
    --mode) mode="$2"; shift 2 ;;
    -h | --help) sed -n '2,17p' "$0"; exit 0 ;;
    -*) echo "bench-ab.sh: unknown option '$1'" >&2; exit 2 ;;
    *) builds+=("$1"); shift ;;
    esac
done
if [ ${#builds[@]} -lt 2 ]; then
    echo "bench-ab.sh: give at least two build directories" >&2
    exit 2
fi
for b in "${builds[@]}"; do
    if [ ! -x "$b/sgrt" ]; then
        echo "bench-ab.sh: $b/sgrt: no such executable" >&2
        exit 2
    fi
done
IFS=, read -r -a scene_list <<<"$scenes"
raw="$(mktemp)"
trap 'rm -f "$raw"' EXIT
for ((i = 1; i <= rounds; ++i)); do
    for b in "${builds[@]}"; do
        for sc in "${scene_list[@]}"; do
            # columns of sgrt bench: accel mode kernel rays build_s mem B/tri median min max Mrays/s
            if ! out="$("$b/sgrt" bench "$ROOT/scenes/$sc.json" --accel "$accels" --kernel "$kernel" \
                --mode "$mode" --runs 5 --builds 1 2>&1)"; then
                echo "bench-ab.sh: $b/sgrt bench $sc failed:" >&2
                echo "$out" >&2
                exit 1
            fi
            awk -v b="$b" -v sc="$sc" -v mode="$mode" -v kernel="$kernel" \
                '$2 == mode && $3 == kernel {print b, sc, $1, $8, $9}' <<<"$out" >>"$raw"
        done
    done
done
python3 - "$raw" "$rounds" <<'EOF'
import statistics, sys
rows = {}
order = []
for line in open(sys.argv[1]):
    b, sc, acc, med, mn = line.split()
    key = (sc, acc, b)
    if key not in rows:
        rows[key] = []
        order.append(key)
    rows[key].append((float(med), float(mn)))
print(f"# {sys.argv[2]} rounds; ms: minimum over all runs, median of the round medians")
print(f"{'scene':18} {'accel':8} {'build':40} {'min_ms':>10} {'median_ms':>10}")
for key in sorted(order, key=lambda k: (k[0], k[1], order.index(k))):
    sc, acc, b = key
    v = rows[key]
    print(f"{sc:18} {acc:8} {b:40} {min(m for _, m in v):10.3f} {statistics.median(m for m, _ in v):10.3f}")
EOF

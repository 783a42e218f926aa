#!/usr/bin/env bash
# scripts/bench-pair.sh — a structure against a baseline, paired in one
# process: every round runs `sgrt bench` once per build and scene with both
# structures (the baseline timed right after the candidate, same rays,
# same process), and the per-process ratio of Mrays/s is the figure.
#
#   scripts/bench-pair.sh [options] BUILD_DIR [BUILD_DIR ...]
#     --rounds N     rounds; each runs every build once per scene (default 3)
#     --scenes LIST  comma-separated scenes of scenes/ (default: all five)
#     --accel A      candidate (default sg-sah-b)
#     --base B       baseline (default bvh)
#     --modes LIST   sgrt bench modes (default primary,diffuse)
#     --out FILE     the raw per-process records as JSON lines (default: none)
#
# Prints per build, scene, mode and kernel: the candidate's and the
# baseline's median Mrays/s over the rounds, the median of the per-process
# ratios with its smallest and largest, the candidate's and the baseline's
# bytes per triangle, and the device and load average of the run.
# Builds are directories with an `sgrt` binary (docs/experiments.md
# "Bounded cells": the builds differ in a default of host/accel/accel.c).
set -euo pipefail
export POCL_AFFINITY="${POCL_AFFINITY:-1}" # docs/decisions.md "Benchmark protocol"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds=3 scenes=head,crytek-sponza,dabrovic-sponza,sibenik,stanford-dragon accel=sg-sah-b base=bvh
modes=primary,diffuse out=""
builds=()
while [ $# -gt 0 ]; do
    case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --scenes) scenes="$2"; shift 2 ;;
    --accel) accel="$2"; shift 2 ;;
    --base) base="$2"; shift 2 ;;
    --modes) modes="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h | --help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "bench-pair.sh: unknown option '$1'" >&2; exit 2 ;;
    *) builds+=("$1"); shift ;;
    esac
done
[ ${#builds[@]} -ge 1 ] || { echo "bench-pair.sh: give a build directory" >&2; exit 2; }
IFS=, read -r -a scene_list <<<"$scenes"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
: >"$tmp/all.jsonl"
for ((i = 1; i <= rounds; ++i)); do
    for b in "${builds[@]}"; do
        for sc in "${scene_list[@]}"; do
            load=$(cut -d' ' -f1 /proc/loadavg)
            if ! "$b/sgrt" bench "$ROOT/scenes/$sc.json" --accel "$accel,$base" --mode "$modes" --kernel both \
                --runs 5 --builds 1 --check 256 --json "$tmp/r.json" >"$tmp/log" 2>&1; then
                echo "bench-pair.sh: $b/sgrt bench $sc failed:" >&2
                cat "$tmp/log" >&2
                exit 1
            fi
            python3 - "$tmp/r.json" "$b" "$i" "$load" >>"$tmp/all.jsonl" <<'PY'
import json, sys
for r in json.load(open(sys.argv[1])):
    r["pair_build"], r["pair_round"], r["pair_load"] = sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    print(json.dumps(r))
PY
        done
    done
done
[ -n "$out" ] && cp "$tmp/all.jsonl" "$out"
python3 - "$tmp/all.jsonl" "$accel" "$base" <<'PY'
import json, statistics, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
cand, base = sys.argv[2], sys.argv[3]
by = {}
for r in recs:
    by.setdefault((r["pair_build"], r["scene"], r["mode"], r["kernel"], r["pair_round"]), {})[r["accel"]] = r
rows = {}
for (b, sc, mode, kern, rnd), d in by.items():
    if cand in d and base in d and "mrays_per_s" in d[cand] and "mrays_per_s" in d[base]:
        rows.setdefault((b, sc, mode, kern), []).append(d)
dev = sorted({r.get("device", "?") for r in recs})
loads = [r["pair_load"] for r in recs]
print(f"# device: {', '.join(dev)}; load average (1 min) at the processes' starts {min(loads):.2f} to {max(loads):.2f}")
print(f"# {cand} against {base}, paired per process; Mrays/s medians over rounds, ratio = median of per-process ratios [min, max]")
print(f"{'build':22} {'scene':16} {'mode':8} {'kernel':7} {cand + ' Mr/s':>13} {base + ' Mr/s':>10} {'ratio':>7} {'[min, max]':>15} {'B/tri':>13}")
nt = {r["scene"]: r["triangles"] for r in recs}
for key in sorted(rows):
    b, sc, mode, kern = key
    v = rows[key]
    ratios = [d[cand]["mrays_per_s"] / d[base]["mrays_per_s"] for d in v]
    mc = statistics.median(d[cand]["mrays_per_s"] for d in v)
    mb = statistics.median(d[base]["mrays_per_s"] for d in v)
    bt = f"{v[0][cand]['mem_bytes'] / nt[sc]:.2f}/{v[0][base]['mem_bytes'] / nt[sc]:.2f}"
    name = sc.split("/")[-1].replace(".json", "")
    print(f"{b[-22:]:22} {name:16} {mode:8} {kern:7} {mc:13.3f} {mb:10.3f} {statistics.median(ratios):7.3f} "
          f"[{min(ratios):.3f}, {max(ratios):.3f}] {bt:>13}")
PY

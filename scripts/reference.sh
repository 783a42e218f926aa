#!/usr/bin/env bash
# scripts/reference.sh — reference images for the error curves (docs/design.md §8,
# docs/pathtrace.md). Reproducible: BVH, fixed seed, 4 bounces, a fixed
# sample count; the path tracer's random numbers are keyed by pixel, sample
# and vertex, so the same command gives the same image bit for bit on the
# same device. References live outside git, in out/references/, and are made
# on demand: an existing file is kept unless --force.
#
# usage: scripts/reference.sh [--force] [--spp N] [--width W --height H] [SCENE...]
#   SCENE  a scene file name of scenes/ without .json (head, sibenik, ...) or
#          builtin:NAME (builtin:cornell). Default: builtin:cornell and every
#          scene of ../shared/scenes that has a scene file in scenes/.
#   --spp N          samples per pixel (default 1024)
#   --width, --height image size (default: the scene's)
# Prints the path of each reference on stdout.
#   SGRT         the sgrt binary (default: $SGRT_BUILD_DIR/sgrt, build/sgrt)
#   SGRT_REF_DIR where references go (default: out/references)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SGRT="${SGRT:-${SGRT_BUILD_DIR:-$ROOT/build}/sgrt}"
REF_DIR="${SGRT_REF_DIR:-$ROOT/out/references}"
# The reference seed differs from the seeds of the curves (scripts/error_curves.sh
# uses 1): a reference that shared their first samples would bias their error low.
REF_SEED=1000003
SPP=1024
FORCE=0
SIZE=()
SIZE_TAG=""
SCENES=()
while [ $# -gt 0 ]; do
    case "$1" in
    --force) FORCE=1 ;;
    --spp) SPP="$2"; shift ;;
    --width) SIZE+=(--width "$2"); W="$2"; shift ;;
    --height) SIZE+=(--height "$2"); H="$2"; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) SCENES+=("$1") ;;
    esac
    shift
done
if [ -n "${W:-}" ] || [ -n "${H:-}" ]; then
    SIZE_TAG="-${W:-w}x${H:-h}"
fi
if [ ${#SCENES[@]} -eq 0 ]; then
    SCENES=(builtin:cornell)
    for d in "$ROOT"/../shared/scenes/*/; do
        n="$(basename "$d")"
        [ -f "$ROOT/scenes/$n.json" ] && SCENES+=("$n")
    done
fi
if [ ! -x "$SGRT" ]; then
    echo "reference: no sgrt binary at $SGRT (build first, or set SGRT)" >&2
    exit 1
fi
mkdir -p "$REF_DIR"
for s in "${SCENES[@]}"; do
    if [[ "$s" == builtin:* ]]; then
        name="${s#builtin:}"
        input=(--builtin "$name")
    else
        name="$s"
        input=("$ROOT/scenes/$s.json")
    fi
    out="$REF_DIR/$name$SIZE_TAG-${SPP}spp.exr"
    if [ -f "$out" ] && [ "$FORCE" -eq 0 ]; then
        echo "$out"
        continue
    fi
    echo "reference: $name, $SPP spp, seed $REF_SEED, bvh" >&2
    "$SGRT" render "${input[@]}" "${SIZE[@]}" --mode pathtrace --accel bvh --spp "$SPP" --bounces 4 \
        --seed "$REF_SEED" --pass-spp 16 -o "$out" --png "${out%.exr}.png" >&2
    echo "$out"
done

#!/usr/bin/env bash
# scripts/error_curves.sh — error against run time for one scene and several
# accels (docs/design.md §8, docs/pathtrace.md): makes the reference if needed
# (scripts/reference.sh), renders with each accel at seed 1, one pass per
# sample, logging RMSE and relative MSE per pass, then plots relative MSE
# against wall time (scripts/error_plot.py) and prints each curve's slope and
# the time to reach relative MSE 0.01.
#
# usage: scripts/error_curves.sh SCENE [--spp N] [--ref-spp N] [--width W --height H]
#                                [--accels "bvh kd sg sg-sah lsg lsg-sah"] [--targets 0.01,0.001]
#   SCENE as for reference.sh (head, builtin:cornell, ...).
# Writes out/error/<scene>[-WxH]-<accel>.csv, the images beside them, and
# out/error/<scene>[-WxH].png.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SGRT="${SGRT:-${SGRT_BUILD_DIR:-$ROOT/build}/sgrt}"
OUT_DIR="${SGRT_ERROR_DIR:-$ROOT/out/error}"
SCENE="${1:?usage: error_curves.sh SCENE [--spp N] [--ref-spp N] [--width W --height H] [--accels LIST]}"
shift
SPP=64
REF_SPP=1024
ACCELS="bvh kd sg sg-sah lsg lsg-sah"
TARGETS="0.01,0.001"
SIZE=()
TAG=""
while [ $# -gt 0 ]; do
    case "$1" in
    --spp) SPP="$2"; shift ;;
    --ref-spp) REF_SPP="$2"; shift ;;
    --width) SIZE+=(--width "$2"); W="$2"; shift ;;
    --height) SIZE+=(--height "$2"); H="$2"; shift ;;
    --accels) ACCELS="$2"; shift ;;
    --targets) TARGETS="$2"; shift ;;
    *) echo "error_curves: unknown argument '$1'" >&2; exit 2 ;;
    esac
    shift
done
if [ -n "${W:-}" ] || [ -n "${H:-}" ]; then
    TAG="-${W:-w}x${H:-h}"
fi
REF="$(SGRT="$SGRT" "$ROOT/scripts/reference.sh" --spp "$REF_SPP" "${SIZE[@]}" "$SCENE" | tail -n 1)"
if [[ "$SCENE" == builtin:* ]]; then
    name="${SCENE#builtin:}"
    input=(--builtin "$name")
else
    name="$SCENE"
    input=("$ROOT/scenes/$SCENE.json")
fi
mkdir -p "$OUT_DIR"
logs=()
for accel in $ACCELS; do
    log="$OUT_DIR/$name$TAG-$accel.csv"
    echo "error_curves: $name, $accel, $SPP spp" >&2
    "$SGRT" render "${input[@]}" "${SIZE[@]}" --mode pathtrace --accel "$accel" --spp "$SPP" --bounces 4 \
        --seed 1 --pass-spp 1 --reference "$REF" --error-log "$log" -o "$OUT_DIR/$name$TAG-$accel.exr" >&2
    logs+=("$accel=$log")
done
python3 "$ROOT/scripts/error_plot.py" --target "$TARGETS" --title "$name$TAG: relative MSE against wall time" \
    -o "$OUT_DIR/$name$TAG.png" "${logs[@]}"

#!/usr/bin/env bash
# scripts/bench-specialise.sh — what "leave out what the scene does not need"
# saves: for every scene of ../shared/scenes and every structure,
# kernel build time cold (no sgrt cache, PoCL's cache off) and cached, bytes
# uploaded, and traversal/raycast time, specialised against --generic (every
# shading feature and buffer, stack sized for the deepest possible tree).
# Writes docs/specialisation.md; raw records in out/specialise/.
#   scripts/bench-specialise.sh [--quick]    (--quick: 256x192, head and sibenik only)
set -euo pipefail
quick=0
if [ "${1:-}" = "--quick" ]; then quick=1; shift; fi
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_build --target sgrt_cli
sgrt="$SGRT_BUILD_DIR/sgrt"
out="$SGRT_ROOT/out/specialise"
rm -rf "$out"; mkdir -p "$out"
accels=$("$sgrt" info --accels | grep -v -e '^brute$' -e '^embree$' | paste -sd, -)
scenes=(head crytek-sponza dabrovic-sponza sibenik stanford-dragon)
size=()
if [ "$quick" = 1 ]; then scenes=(head sibenik); size=(--width 256 --height 192); fi
for scene in "${scenes[@]}"; do
    for variant in specialised generic; do
        flag=(); [ "$variant" = generic ] && flag=(--generic)
        cache="$out/cache-$scene-$variant"
        # Cold: an empty sgrt cache and PoCL's own kernel cache disabled.
        SGRT_CACHE_DIR="$cache" POCL_KERNEL_CACHE=0 "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$accels" \
            --mode raycast,primary --runs 1 --warmup 0 --builds 1 --check 0 "${size[@]}" "${flag[@]}" \
            --json "$out/$scene-$variant-cold.json" > /dev/null
        # Cached (a new process: sgrt's disk cache) and timed.
        SGRT_CACHE_DIR="$cache" "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$accels" \
            --mode raycast,primary --runs 5 --warmup 1 --builds 1 --check 64 "${size[@]}" "${flag[@]}" \
            --json "$out/$scene-$variant.json" | tee "$out/$scene-$variant.txt"
    done
done
/usr/bin/python3 "$SGRT_ROOT/scripts/specialise_report.py" "$out" "$SGRT_ROOT/docs/specialisation.md"

#!/usr/bin/env bash
# scripts/bench-exactness.sh — mismatches of every structure and of Embree
# against the double-precision host oracle on the stiff ray classes of
# docs/exactness.md (tests/tools/exactness.c), as a markdown table.
#   scripts/bench-exactness.sh [OUT.md]      (default: stdout)
# SGRT_BUILD_DIR as in setup.sh; SGRT_EXACTNESS_ACCELS overrides the list;
# SGRT_KERNEL_DIR=DIR runs the kernels of another tree (a before/after
# comparison of the triangle test); SGRT_EXACTNESS_ORACLE=DIR keeps the
# oracle's hits there for the next run (the same rays).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_build --target sgrt_exactness
out="${1:-/dev/stdout}"
tool="$SGRT_BUILD_DIR/sgrt_exactness"
accels="${SGRT_EXACTNESS_ACCELS:-brute,sg,sg-sah,lsg,lsg-sah,bvh,kd,embree}"
device="$("$SGRT_BUILD_DIR/sgrt" info --devices 2>/dev/null | head -3 | tr '\n' ' ')"
{
    echo "Device: $device"
    echo "Kernels: ${SGRT_KERNEL_DIR:-embedded ($(git -C "$SGRT_ROOT" rev-parse --short HEAD))}; $(date -u '+%Y-%m-%d %H:%M UTC')"
    echo
    echo "| class | structure | kernel | rays | differ | interior hits lost | t beyond 1e-5 | worst t error |"
    echo "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |"
    n=0
    run() {
        n=$((n + 1))
        local keep=()
        [ -n "${SGRT_EXACTNESS_ORACLE:-}" ] && keep=(--oracle "$SGRT_EXACTNESS_ORACLE/class$n.hits")
        "$tool" "$@" "${keep[@]}" --accel "$accels" | sed "s/^| [^|]* |/| $label |/"
    }
    label="head, telephoto 15000 units, 0.045 deg, 512x384"
    run "$SGRT_ROOT/scenes/head.json" telephoto:15000:0.045 --rays 196608
    label="head, origins 15000 units away, random directions into the box"
    run "$SGRT_ROOT/scenes/head.json" far:15000 --rays 100000
    label="conference, one diffuse bounce (every 64th of 1024x768)"
    run "$SGRT_ROOT/scenes/conference.json" bounce --sample 64
    label="teapot-in-stadium, rays at torus edges and vertices from 300 units"
    run builtin:teapot-in-stadium edges:300:12 --rays 100000
    label="bunny x 1e7, rays at edges and vertices from inside its box"
    run "$SGRT_ROOT/scenes/stanford-bunny.json" edges:1e6:0 --scale 1e7 --rays 50000
} > "$out"

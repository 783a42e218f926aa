#!/usr/bin/env bash
# scripts/demo.sh — set up, build, and render the built-in Cornell box twice:
# raycast (Whitted: point light, shadows, Lambert) to out/demo.exr and
# out/demo.png, and path traced (the emissive ceiling quad as an area light,
# indirect light, 4 bounces) to out/demo-pathtrace.exr and .png.
# Extra arguments go to both `sgrt render` calls (e.g. --accel kd,
# --width 256 --height 256, --eye 278,273,-600). SGRT_DEMO_SPP sets the
# path tracer's samples per pixel (default 16, so that the demo stays under
# 30 s on 2 cores even when they are shared: the README's demo section gives
# the measured times).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_build --target sgrt_cli
mkdir -p "$SGRT_ROOT/out"
SGRT="$SGRT_BUILD_DIR/sgrt"
"$SGRT" render --builtin cornell -o "$SGRT_ROOT/out/demo.exr" --png "$SGRT_ROOT/out/demo.png" "$@"
"$SGRT" render --builtin cornell --mode pathtrace --spp "${SGRT_DEMO_SPP:-16}" \
    -o "$SGRT_ROOT/out/demo-pathtrace.exr" --png "$SGRT_ROOT/out/demo-pathtrace.png" "$@"
echo "demo: out/demo.png (raycast) and out/demo-pathtrace.png (path traced), EXR beside each"

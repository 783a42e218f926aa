#!/usr/bin/env bash
# scripts/demo.sh — set up, build, and render the built-in Cornell box to
# out/demo.exr and out/demo.png. Extra arguments go to `sgrt render`
# (e.g. --accel bvh, --width 1024 --height 1024).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_build --target sgrt_cli
mkdir -p "$SGRT_ROOT/out"
"$SGRT_BUILD_DIR/sgrt" render --builtin cornell -o "$SGRT_ROOT/out/demo.exr" --png "$SGRT_ROOT/out/demo.png" "$@"
echo "demo: out/demo.exr and out/demo.png"

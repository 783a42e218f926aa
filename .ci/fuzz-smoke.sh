#!/usr/bin/env bash
# .ci/fuzz-smoke.sh — a short bounded fuzzing run for CI (docs/design.md §7): every
# harness of tests/fuzz for 20 s from the committed seed corpus (about two
# minutes in all with the build). Fails on any crash, hang or OOM. Runs as
# root in CI, where scripts/fuzz.sh installs libclang-rt-14-dev if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
export SGRT_FUZZ_BUILD_DIR="${SGRT_FUZZ_BUILD_DIR:-$PWD/build-fuzz-ci}"
export SGRT_FUZZ_OUT="$SGRT_FUZZ_BUILD_DIR/fuzz-smoke"
rm -rf "$SGRT_FUZZ_OUT"
scripts/fuzz.sh "${SGRT_FUZZ_SECONDS:-20}" obj mtl ply json rays

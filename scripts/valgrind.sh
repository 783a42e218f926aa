#!/usr/bin/env bash
# scripts/valgrind.sh — valgrind memcheck over the host code: a Debug build
# without sanitizers in its own build directory, then the CTest suite with
# every test executable run under
#   valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite
#            --suppressions=.ci/valgrind.supp
# (CMake's CROSSCOMPILING_EMULATOR: ctest keeps each test's environment,
# timeout and labels; a test fails on any memcheck error or definite leak).
# .ci/valgrind.supp names only the OpenCL runtime (PoCL, LLVM, the ICD
# loader, hwloc), never sgrt's own code.
#   SGRT_BUILD_DIR        build directory (default: build-valgrind)
#   SGRT_VALGRIND_LABELS  ctest label regex (default: unit|regression; add
#                         |kernel for the kernel tests, slow under valgrind)
#   SGRT_VALGRIND_TIMEOUT per-test limit in seconds (default 7200; the test
#                         property SGRT_TEST_TIMEOUT, which ctest --timeout
#                         cannot raise)
#   SGRT_TEST_FILTER      cmocka case pattern ('*', '?'), read by every test
#                         executable (tests/support/support.c): split a slow
#                         test, e.g. SGRT_TEST_FILTER='test_teapot*' -R test_extreme
#   further arguments go to ctest (e.g. -R test_image)
# The install_consumer test (a shell script) and child processes of a test
# run without valgrind.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export SGRT_BUILD_DIR="${SGRT_BUILD_DIR:-$ROOT/build-valgrind}"
export SGRT_BUILD_TYPE=Debug
LABELS="${SGRT_VALGRIND_LABELS:-unit|regression}"

if ! command -v valgrind >/dev/null 2>&1; then
    if [ "$(id -u)" -eq 0 ]; then
        echo "valgrind.sh: installing valgrind" >&2
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends valgrind >/dev/null
    else
        echo "valgrind.sh: valgrind is missing. Run: sudo apt-get install -y valgrind" >&2
        exit 1
    fi
fi
VALGRIND="$(command -v valgrind)"
EMULATOR="$VALGRIND;--error-exitcode=1;--leak-check=full;--errors-for-leak-kinds=definite"
EMULATOR="$EMULATOR;--suppressions=$ROOT/.ci/valgrind.supp;--num-callers=30;--quiet"
TIMEOUT="${SGRT_VALGRIND_TIMEOUT:-7200}"
SGRT_CMAKE_ARGS="-DSGRT_WERROR=ON -DSGRT_SANITIZE= -DSGRT_TEST_TIMEOUT=$TIMEOUT"
SGRT_CMAKE_ARGS="$SGRT_CMAKE_ARGS -DCMAKE_CROSSCOMPILING_EMULATOR=$EMULATOR"
export SGRT_CMAKE_ARGS
# shellcheck source=scripts/setup.sh
source "$ROOT/scripts/setup.sh"
sgrt_build
# Be honest about what ran: every cmocka test must be wrapped.
if ! grep -q "valgrind\" \"--error-exitcode=1\"" "$SGRT_BUILD_DIR/CTestTestfile.cmake"; then
    echo "valgrind.sh: the tests in $SGRT_BUILD_DIR are not run under valgrind (CMake too new?)" >&2
    exit 1
fi
# Kernel binaries compiled under valgrind's CPU (no AVX-512) stay apart from
# those of native builds: sgrt's cache is per build directory, PoCL's here too.
export POCL_CACHE_DIR="$SGRT_BUILD_DIR/pocl-cache"
mkdir -p "$POCL_CACHE_DIR"
cd "$SGRT_BUILD_DIR"
ctest --output-on-failure -L "$LABELS" "$@"

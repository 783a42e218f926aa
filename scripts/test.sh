#!/usr/bin/env bash
# scripts/test.sh — set up, build (warnings are errors), and run every test
# with CTest. Extra arguments go to ctest (e.g. -L unit, -R conformance).
#   SGRT_BUILD_DIR, SGRT_BUILD_TYPE, SGRT_CMAKE_ARGS as in scripts/setup.sh
#   SGRT_TEST_TIER=full   every case (.ci/run); default: the default tier
#                         (README "Tests", tests/support/support.h)
#   SGRT_TEST_JOBS=N      tests run at once (default: the number of cores)
#   SGRT_REQUIRE_DEVICE=1 no OpenCL device fails the kernel tests (.ci/run)
set -euo pipefail
SGRT_CMAKE_ARGS="-DSGRT_WERROR=ON ${SGRT_CMAKE_ARGS:-}"
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_need_libclc
sgrt_need_python
sgrt_build
# Kernel binaries of this build go to a cache inside the build directory.
export SGRT_CACHE_DIR="$SGRT_BUILD_DIR/kernel-cache"
cd "$SGRT_BUILD_DIR"
# Each test carries its own CTest TIMEOUT (SGRT_TEST_TIMEOUT, 900 s by default;
# kernel_gpu_compile 600 s, install_consumer 300 s), which `ctest --timeout`
# cannot raise: configure with -DSGRT_TEST_TIMEOUT=SECONDS for a longer limit.
echo "test.sh: tier ${SGRT_TEST_TIER:-default}, ${SGRT_TEST_JOBS:-$(nproc)} at once"
ctest --output-on-failure -j "${SGRT_TEST_JOBS:-$(nproc)}" "$@"

# tests/support/need-device.sh — sourced by the shell tests that run the
# sgrt command on the OpenCL device (tests/regression/*.sh). As
# sgrt_test_need_device (support.h) for the cmocka tests and
# python/tests/conftest.py for pytest: `sgrt_need_device SGRT` returns when
# that sgrt command finds a device; else the test is skipped (exit 77, the
# SKIP_RETURN_CODE of these CTests), or fails (exit 1) under
# SGRT_REQUIRE_DEVICE=1 (.ci/run: in CI a test that needs the device must
# not pass as skipped).
sgrt_need_device() {
    local out
    if out=$("$1" info --devices 2>&1); then
        return 0
    fi
    if [ "${SGRT_REQUIRE_DEVICE:-}" = 1 ]; then
        echo "no OpenCL device, and SGRT_REQUIRE_DEVICE=1 makes that a failure: $out" >&2
        exit 1
    fi
    echo "no OpenCL device: skipped ($out)" >&2
    exit 77
}

#!/usr/bin/env bash
# scripts/setup.sh — install what sgrt needs (Debian packages) and configure
# a build directory. Sourced by demo.sh, test.sh and bench scripts; safe to
# run again (it only installs what is missing).
#   SGRT_BUILD_DIR   build directory (default: build)
#   SGRT_BUILD_TYPE  CMake build type (default: Release)
#   SGRT_CMAKE_ARGS  extra CMake arguments (e.g. -DSGRT_SANITIZE=address,undefined)
set -euo pipefail

SGRT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SGRT_BUILD_DIR="${SGRT_BUILD_DIR:-$SGRT_ROOT/build}"
SGRT_BUILD_TYPE="${SGRT_BUILD_TYPE:-Release}"

# Debian packages: compiler and build tools, OpenCL (PoCL on the CPU and the
# ICD loader), OpenEXR 3 (C API), libpng, zlib, cJSON, cmocka; Embree 3 is
# the optional comparison and oracle; Open MPI (library and mpirun) the
# optional MPI front end of sgrt render and its test (docs/mpi.md).
SGRT_PACKAGES=(build-essential cmake pkg-config ocl-icd-opencl-dev opencl-c-headers pocl-opencl-icd
               libopenexr-dev libpng-dev zlib1g-dev libcjson-dev libcmocka-dev libembree-dev
               libopenmpi-dev openmpi-bin)

sgrt_missing_packages() {
    local missing=()
    for p in "${SGRT_PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    echo "${missing[@]:-}"
}

sgrt_install() {
    local missing
    missing="$(sgrt_missing_packages)"
    if [ -z "$missing" ]; then
        return 0
    fi
    if [ "$(id -u)" -eq 0 ]; then
        echo "setup: installing $missing" >&2
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        # shellcheck disable=SC2086
        apt-get install -y -qq --no-install-recommends $missing >/dev/null
    else
        echo "setup: missing Debian packages. Run:" >&2
        echo "  sudo apt-get install -y $missing" >&2
        exit 1
    fi
}

sgrt_configure() {
    local extra=()
    if [ -n "${SGRT_CMAKE_ARGS:-}" ]; then
        # shellcheck disable=SC2206
        extra=(${SGRT_CMAKE_ARGS})
    fi
    cmake -S "$SGRT_ROOT" -B "$SGRT_BUILD_DIR" -DCMAKE_BUILD_TYPE="$SGRT_BUILD_TYPE" "${extra[@]}" >/dev/null
}

sgrt_build() {
    cmake --build "$SGRT_BUILD_DIR" -j "$(nproc)" "$@"
}

# Plots of the benchmark scripts: matplotlib for the system python3 (Debian's
# python3-matplotlib); without it the scripts write their tables only.
sgrt_need_matplotlib() {
    /usr/bin/python3 -c "import matplotlib" 2>/dev/null && return 0
    if [ "$(id -u)" -eq 0 ]; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-matplotlib >/dev/null
    else
        echo "setup: plots need python3-matplotlib: sudo apt-get install -y python3-matplotlib" >&2
    fi
}

# The GPU compile check (tests/kernel/gpu-compile.sh) links the OpenCL
# builtins as a driver would when libclc is there (Debian's libclc-15, for the
# LLVM of PoCL's clang; 77,554 kB installed). scripts/test.sh asks for it;
# rendering does not need it, and without it the check compiles with the
# builtins unlinked.
sgrt_need_libclc() {
    [ -r /usr/lib/clc/amdgcn--amdhsa.bc ] && [ -r /usr/lib/clc/nvptx64--nvidiacl.bc ] && return 0
    if [ "$(id -u)" -eq 0 ]; then
        echo "setup: installing libclc-15 (GPU compile check)" >&2
        if ! { apt-get update -qq &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libclc-15 >/dev/null; }; then
            echo "setup: libclc-15 not installed; the GPU compile check runs with its builtins unlinked" >&2
        fi
    else
        echo "setup: the GPU compile check links builtins with libclc: sudo apt-get install -y libclc-15" >&2
    fi
}

# The Python package's test (tests/python/pytest.sh) needs a virtual
# environment of the system python3: Debian's python3-venv (pip comes with
# it); scripts/test.sh asks for it.
sgrt_need_python() {
    [ -x /usr/bin/python3 ] && dpkg-query -W -f='${Status}' python3-venv 2>/dev/null | grep -q "install ok installed" &&
        return 0
    if [ "$(id -u)" -eq 0 ]; then
        echo "setup: installing python3-venv (Python package test)" >&2
        if ! { apt-get update -qq &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3 python3-venv >/dev/null; }; then
            echo "setup: python3-venv not installed; the Python package test is skipped" >&2
        fi
    else
        echo "setup: the Python package test needs python3-venv: sudo apt-get install -y python3-venv" >&2
    fi
}

sgrt_install
sgrt_configure

#!/usr/bin/env bash
# tests/python/pytest.sh BUILD_DIR SOURCE_DIR SGRT_CLI — the Python package
# as a user gets it: a virtual environment under BUILD_DIR/python-venv,
# `pip install SOURCE_DIR/python` into it (scikit-build-core builds
# libsgrt.so with the project's CMake; its build tree is kept in
# BUILD_DIR/python-build so that a second run only rebuilds what changed),
# then pytest on python/tests. Exit 77 (CTest: skipped) when the system
# python3 cannot make a virtual environment (scripts/setup.sh
# sgrt_need_python installs python3-venv as root).
set -euo pipefail
BUILD="$1" SRC="$2" CLI="$3"
PY=/usr/bin/python3
[ -x "$PY" ] || PY="$(command -v python3 || true)"
VENV="$BUILD/python-venv"
if [ -z "$PY" ]; then
    echo "pytest.sh: no python3 (apt-get install python3 python3-venv)" >&2
    exit 77
fi
if [ ! -x "$VENV/bin/python" ]; then
    rm -rf "$VENV"
    if ! "$PY" -m venv "$VENV" >/dev/null 2>&1; then
        rm -rf "$VENV"
        echo "pytest.sh: $PY -m venv failed (apt-get install python3-venv)" >&2
        exit 77
    fi
fi
"$VENV/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip >/dev/null 2>&1 || true
"$VENV/bin/python" -m pip install -q --disable-pip-version-check \
    --config-settings=build-dir="$BUILD/python-build" "$SRC/python[test]"
cd "$SRC/python"
export SGRT_CLI="$CLI"
exec "$VENV/bin/python" -m pytest -q -p no:cacheprovider tests

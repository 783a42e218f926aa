#!/usr/bin/env bash
# check-install.sh BUILD_DIR SOURCE_DIR — install sgrt into a temporary
# prefix, then build and run a consumer through the CMake package config and
# through pkg-config, and run the installed sgrt (it must find its kernels).
set -euo pipefail
build="$1"; src="$2"
prefix="$(mktemp -d)"; trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
cmake -S "$src/tests/install" -B "$prefix/consumer-build" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$prefix/consumer-build" >/dev/null
"$prefix/consumer-build/consumer"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig:$prefix/lib/x86_64-linux-gnu/pkgconfig:${PKG_CONFIG_PATH:-}"
# shellcheck disable=SC2046
cc -o "$prefix/consumer-pc" "$src/tests/install/consumer.c" $(pkg-config --cflags --libs --static sgrt)
"$prefix/consumer-pc"
"$prefix/bin/sgrt" info --builtin one-triangle >/dev/null
echo "1 passed, 0 failed"

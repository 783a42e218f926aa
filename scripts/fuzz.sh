#!/usr/bin/env bash
# scripts/fuzz.sh — run the libFuzzer harnesses of tests/fuzz, one target at
# a time (one process, -jobs not used: the machine is shared), and print
# executions, exec/s, corpus size, crashes, hangs and out-of-memory inputs.
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 60; obj mtl ply json rays)
# Environment: SGRT_FUZZ_BUILD_DIR (default build-fuzz), SGRT_FUZZ_OUT
# (default $SGRT_FUZZ_BUILD_DIR/fuzz-out), SGRT_FUZZ_MAX_LEN (default 4096).
# Each target starts from a copy of the committed seed corpus and keeps its
# grown corpus in $SGRT_FUZZ_OUT/<target>/corpus between runs; crashing or
# hanging inputs land in $SGRT_FUZZ_OUT/<target>/artifacts (make each a
# regression test in tests/regression). Exit status 1 when any target found
# a crash, hang or OOM.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
secs="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(obj mtl ply json rays)
build="${SGRT_FUZZ_BUILD_DIR:-$root/build-fuzz}"
out="${SGRT_FUZZ_OUT:-$build/fuzz-out}"
maxlen="${SGRT_FUZZ_MAX_LEN:-4096}"

# libFuzzer is part of compiler-rt (Debian: libclang-rt-14-dev).
rt_ok() { ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; }
if ! command -v clang >/dev/null || ! rt_ok; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        echo "fuzz: installing clang and libclang-rt-14-dev" >&2
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-14-dev >/dev/null
    else
        echo "fuzz: clang with libFuzzer is required (apt-get install clang libclang-rt-14-dev)" >&2
        exit 2
    fi
fi
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=Debug -DSGRT_WERROR=ON \
    -DSGRT_BUILD_FUZZ=ON -DSGRT_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}") >/dev/null

status=0
printf '%-6s %6s %10s %8s %7s %8s %7s %6s\n' target seconds execs exec/s corpus crashes hangs ooms
for t in "${targets[@]}"; do
    dir="$out/$t"
    mkdir -p "$dir/corpus" "$dir/artifacts"
    cp -n "$root/tests/fuzz/corpus/$t/"* "$dir/corpus/" 2>/dev/null || true
    before_c=$(ls "$dir/artifacts" | grep -c '^crash-' || true)
    before_h=$(ls "$dir/artifacts" | grep -c '^timeout-' || true)
    before_o=$(ls "$dir/artifacts" | grep -c '^oom-' || true)
    start=$(date +%s)
    set +e
    "$build/tests/fuzz/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len="$maxlen" \
        -dict="$root/tests/fuzz/dict/$t.dict" -artifact_prefix="$dir/artifacts/" -print_final_stats=1 \
        "$dir/corpus" >"$dir/log" 2>&1
    set -e
    el=$(( $(date +%s) - start ))
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log" | tail -1)
    nc=$(( $(ls "$dir/artifacts" | grep -c '^crash-' || true) - before_c ))
    nh=$(( $(ls "$dir/artifacts" | grep -c '^timeout-' || true) - before_h ))
    no=$(( $(ls "$dir/artifacts" | grep -c '^oom-' || true) - before_o ))
    # libFuzzer stops at the first crash; ASan/UBSan reports are crashes too
    if grep -q 'ERROR: AddressSanitizer\|runtime error:\|ERROR: libFuzzer: deadly signal' "$dir/log" && [ "$nc" -eq 0 ]; then
        nc=1
    fi
    corpus=$(ls "$dir/corpus" | wc -l)
    printf '%-6s %6s %10s %8s %7s %8s %7s %6s\n' "$t" "$el" "${execs:-?}" "${rate:-?}" "$corpus" "$nc" "$nh" "$no"
    if [ "$nc" -ne 0 ] || [ "$nh" -ne 0 ] || [ "$no" -ne 0 ]; then
        status=1
        echo "  $t: see $dir/log and $dir/artifacts/" >&2
        grep -m3 'ERROR\|runtime error\|SUMMARY' "$dir/log" | sed 's/^/  /' >&2 || true
    fi
done
exit $status

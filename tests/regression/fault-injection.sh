#!/usr/bin/env bash
# fault-injection.sh SGRT [WORKDIR] — fault injection: every failure point of the
# representative runs, failed in turn (host/util/fault.h, docs/faults.md).
#
# Runs (each for --accel sg, lsg and bvh, on the builtin Cornell box at
# 32x24): raycast render (EXR + PNG), path tracing with a reference and an
# error log, trace of a ray file to a hits file, bench with JSON.
# For each run: SGRT_FAULT=count gives the calls of each kind; then for
# every kind and every N from 1 to that count (or, where the count is over
# SGRT_FAULT_MAX, that many N evenly spaced from the first call to the
# last; 0, the default, means every call), the run is repeated with
# SGRT_FAULT=KIND:N under a timeout (SGRT_FAULT_TIMEOUT, 120 s) and must end
# cleanly:
#   - the failure was injected (the "sgrt-fault: injected" line; a point
#     past the calls a run made this time, with exit 0, is counted as not
#     reached, not as a failure);
#   - no timeout, no signal, no sanitizer report;
#   - either it failed (non-zero exit) with an "sgrt: ..." message and every
#     output is the previous file (a sentinel placed before the run), or it
#     recovered (exit 0: a cache fault, a fallback) and every output is new;
#   - no temporary or staging file is left beside the outputs.
# The kernel cache is warm (made by the count runs), except for the kinds
# "cache" and "cl-build", which are counted and run on an empty cache, so
# that the cache writes and the builds from source occur.
# Prints one line per run and kind and a total; exit 1 on any unclean end.
set -uo pipefail
SGRT=${1:?usage: fault-injection.sh SGRT [WORKDIR]}
# shellcheck source=../support/need-device.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/need-device.sh"
sgrt_need_device "$SGRT"
WORK=${2:-$(mktemp -d "${TMPDIR:-/tmp}/sgrt-fault.XXXXXX")}
MAX=${SGRT_FAULT_MAX:-0}
# The CTest (CMakeLists.txt) also sets SGRT_FAULT_MAX_DEFAULT_TIER: outside
# the full tier (SGRT_TEST_TIER=full, .ci/run) at most that many points of
# each kind per run, still evenly spaced from the first call to the last.
TIER_MAX=${SGRT_FAULT_MAX_DEFAULT_TIER:-}
if [ -n "$TIER_MAX" ] && [ "${SGRT_TEST_TIER:-}" != full ] && { [ "$MAX" -eq 0 ] || [ "$MAX" -gt "$TIER_MAX" ]; }; then
    MAX=$TIER_MAX
fi
TIMEOUT=${SGRT_FAULT_TIMEOUT:-120}
ACCELS=${SGRT_FAULT_ACCELS:-sg lsg bvh}
RUNS=${SGRT_FAULT_RUNS:-raycast pathtrace trace bench}
KINDS=${SGRT_FAULT_KINDS:-alloc cl-buffer cl-build cl-kernel cl-launch cl-read open read write cache}
mkdir -p "$WORK"
export SGRT_CACHE_DIR="$WORK/cache"
unset SGRT_NO_CACHE SGRT_FAULT
SIZE="--width 32 --height 24"
OUT="$WORK/out"
mkdir -p "$OUT"

# Inputs: a reference image and a ray file (64 rays from the box's centre).
"$SGRT" render --builtin cornell --accel bvh $SIZE --mode pathtrace --spp 2 -o "$WORK/ref.exr" 2>/dev/null ||
    { echo "setup: reference render failed"; exit 1; }
perl -e 'my @r; for my $i (0..63) { my ($a,$b)=($i*0.7, $i*0.31);
    push @r, 278,274,280,0, cos($a)*sin($b+0.1), sin($a)*sin($b+0.1), cos($b+0.1), 1e30 }
    print pack("a8 V V", "SGRAYS1", 64, 0), pack("f<*", @r)' > "$WORK/in.rays"

outputs_of() { # run -> output paths
    case $1 in
    raycast) echo "$OUT/r.exr $OUT/r.png" ;;
    pathtrace) echo "$OUT/p.exr $OUT/p.png $OUT/p.csv" ;;
    trace) echo "$OUT/t.hits" ;;
    bench) echo "$OUT/b.json" ;;
    esac
}
command_of() { # run accel -> arguments
    case $1 in
    raycast) echo "render --builtin cornell --accel $2 $SIZE -o $OUT/r.exr" ;;
    pathtrace) echo "render --builtin cornell --accel $2 $SIZE --mode pathtrace --spp 2 --pass-spp 1 --reference $WORK/ref.exr --error-log $OUT/p.csv -o $OUT/p.exr" ;;
    trace) echo "trace --builtin cornell --accel $2 --rays $WORK/in.rays --hits $OUT/t.hits" ;;
    bench) echo "bench --builtin cornell --accel $2 --mode primary --kernel single $SIZE --warmup 0 --runs 1 --builds 1 --check 16 --json $OUT/b.json" ;;
    esac
}

SENTINEL="$WORK/sentinel"
echo "previous output, must survive a failed run" > "$SENTINEL"
total=0 failed_clean=0 recovered=0 bad=0 skipped=0
report="$WORK/report.txt"
: > "$report"
for accel in $ACCELS; do
    for run in $RUNS; do
        args=$(command_of "$run" "$accel")
        outs=$(outputs_of "$run")
        counts=$(SGRT_FAULT=count timeout "$TIMEOUT" "$SGRT" $args 2>&1 >/dev/null | grep '^sgrt-fault-count:') ||
            { echo "$accel $run: count run failed"; bad=$((bad + 1)); continue; }
        rm -rf "$WORK/cold-cache"
        cold=$(SGRT_CACHE_DIR="$WORK/cold-cache" SGRT_FAULT=count timeout "$TIMEOUT" "$SGRT" $args 2>&1 >/dev/null |
            grep '^sgrt-fault-count:') || { echo "$accel $run: cold count run failed"; bad=$((bad + 1)); continue; }
        for kind in $KINDS; do
            c=$counts
            case $kind in cache | cl-build) c=$cold ;; esac
            n_calls=$(sed -n "s/.* $kind=\([0-9]*\).*/\1/p" <<< "$c")
            # every call, or MAX of them evenly spaced from the first to the last
            points=$(awk -v c="$n_calls" -v m="$MAX" 'BEGIN {
                if (m <= 1 || c <= m) { for (i = 1; i <= c; i++) print i; exit }
                for (i = 0; i < m; i++) { n = 1 + int(i * (c - 1) / (m - 1) + 0.5); if (n != last) print n; last = n } }')
            k_total=0 k_fail=0 k_rec=0 k_bad=0 k_skip=0
            for n in $points; do
                for f in $outs; do cp "$SENTINEL" "$f"; done
                cache=$SGRT_CACHE_DIR
                if [ "$kind" = cache ] || [ "$kind" = cl-build ]; then
                    cache="$WORK/cold-cache"
                    rm -rf "$cache"
                fi
                log="$WORK/stderr.txt"
                SGRT_CACHE_DIR=$cache SGRT_FAULT=$kind:$n timeout "$TIMEOUT" "$SGRT" $args >/dev/null 2>"$log"
                rc=$?
                why=""
                if ! grep -q "^sgrt-fault: injected $kind #$n" "$log"; then
                    # fewer calls than the count run made (an order that depends
                    # on threads): not a failure point this time; reported
                    if [ $rc -eq 0 ]; then
                        k_skip=$((k_skip + 1))
                        echo "$accel $run $kind:$n rc=0 not reached" >> "$report"
                        continue
                    fi
                    why="not injected, yet exit $rc"
                fi
                grep -qE 'AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|runtime error:' "$log" &&
                    why="sanitizer report"
                [ $rc -ge 124 ] && why="exit $rc (timeout or signal)"
                ls "$OUT" | grep -qE '\.tmp-|\.stage-' && why="temporary file left"
                if [ -z "$why" ] && [ $rc -ne 0 ]; then
                    grep -v '^sgrt-fault' "$log" | grep -q '^sgrt: ' || why="no message"
                    for f in $outs; do
                        [ ! -e "$f" ] || cmp -s "$f" "$SENTINEL" || why="output $f changed"
                    done
                    [ -z "$why" ] && k_fail=$((k_fail + 1))
                    msg=$(grep -v '^sgrt-fault' "$log" | grep '^sgrt: ' | head -1)
                elif [ -z "$why" ]; then
                    for f in $outs; do
                        [ -s "$f" ] && ! cmp -s "$f" "$SENTINEL" || why="exit 0 without output $f"
                    done
                    [ -z "$why" ] && k_rec=$((k_rec + 1))
                    msg="(recovered, exit 0)"
                fi
                rm -f "$OUT"/*.tmp-* "$OUT"/*.stage-*
                k_total=$((k_total + 1))
                if [ -n "$why" ]; then
                    k_bad=$((k_bad + 1))
                    echo "UNCLEAN $accel $run $kind:$n rc=$rc: $why"
                    sed 's/^/    /' "$log" | head -20
                    msg="UNCLEAN: $why"
                fi
                echo "$accel $run $kind:$n rc=$rc $msg" >> "$report"
            done
            [ "$n_calls" -gt 0 ] &&
                printf '%-4s %-9s %-9s calls %4d  injected %4d  failed cleanly %4d  recovered %4d  unclean %d%s\n' \
                    "$accel" "$run" "$kind" "$n_calls" "$k_total" "$k_fail" "$k_rec" "$k_bad" \
                    "$([ $k_skip -gt 0 ] && echo "  (not reached: $k_skip)")"
            total=$((total + k_total)); failed_clean=$((failed_clean + k_fail))
            recovered=$((recovered + k_rec)); bad=$((bad + k_bad)); skipped=$((skipped + k_skip))
        done
    done
done
echo "total: $total failure points injected, $failed_clean failed cleanly, $recovered recovered, $bad unclean," \
    "$skipped not reached (report: $report)"
[ "$bad" -eq 0 ]

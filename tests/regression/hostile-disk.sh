#!/usr/bin/env bash
# hostile-disk.sh SGRT [WORKDIR] — partial and hostile
# state on disk (docs/faults.md).
#   - corrupt kernel cache entries (bit flips in the payload, truncation,
#     zeros, a wrong key, an entry of another device, the old format): the
#     render succeeds, says once under --verbose that the entry was rejected,
#     compiles once, and the rewritten entry is loaded by the next run;
#   - concurrent writers of one entry into an empty cache all succeed and
#     leave one valid entry;
#   - a cache directory that cannot be created, and one that cannot be
#     written (file size limit): the render succeeds without a cache;
#   - an output directory removed during a render: a clear error, no hang;
#   - a file size limit hit while writing the EXR, the hits file, the JSON
#     and the error log: exit non-zero, a message, the previous file intact,
#     no temporary left. (The PNG is written after the EXR, which is always
#     larger, so the limit cannot reach it alone: fault-injection.sh fails
#     its open and its write instead.)
set -uo pipefail
SGRT=${1:?usage: hostile-disk.sh SGRT [WORKDIR]}
# shellcheck source=../support/need-device.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/need-device.sh"
sgrt_need_device "$SGRT"
WORK=${2:-$(mktemp -d "${TMPDIR:-/tmp}/sgrt-disk.XXXXXX")}
mkdir -p "$WORK"
unset SGRT_NO_CACHE SGRT_FAULT
SIZE="--width 32 --height 24"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }
sentinel="$WORK/sentinel"
echo "previous output, must survive a failed run" > "$sentinel"

# ---- corrupt cache entries ---------------------------------------------------
export SGRT_CACHE_DIR="$WORK/cache"
render() { "$SGRT" render --builtin cornell --accel bvh $SIZE -o "$WORK/c.exr" --verbose "$@"; }
rm -rf "$SGRT_CACHE_DIR"
render 2>/dev/null || fail "warm-up render"
entry=$(ls "$SGRT_CACHE_DIR"/*.bin | head -1)
cp "$entry" "$WORK/good.bin"
size=$(stat -c %s "$entry")
# the key starts after magic (8) and key length (4); "dev=" marks the device
devoff=$(grep -abo 'dev=' "$entry" | head -1 | cut -d: -f1)
corrupt() { # name: make $entry corrupt from the good copy
    cp "$WORK/good.bin" "$entry"
    case $1 in
    bitflip) # same size, header and key intact: 8 bytes flipped in the second half
        for off in $((size / 2 + 17)) $((size * 3 / 4)) $((size - 9)); do
            printf '\xa5\x5a\xff\x00\x13\x37\xc3\x3c' | dd of="$entry" bs=1 seek=$off conv=notrunc status=none
        done ;;
    truncated) truncate -s $((size / 2)) "$entry" ;;
    zeros) head -c "$size" /dev/zero > "$entry" ;;
    wrong-key) printf 'X' | dd of="$entry" bs=1 seek=20 conv=notrunc status=none ;;
    other-device) printf 'Z' | dd of="$entry" bs=1 seek=$((devoff + 4)) conv=notrunc status=none ;;
    old-format) printf 'SGRTKB1' | dd of="$entry" bs=1 seek=0 conv=notrunc status=none ;;
    trailing) printf 'junk' >> "$entry" ;;
    esac
}
for kind in bitflip truncated zeros wrong-key other-device old-format trailing; do
    corrupt $kind
    log="$WORK/corrupt-$kind.txt"
    render > /dev/null 2> "$log"
    rc=$?
    rejected=$(grep -c 'kernel cache entry .* rejected\|refused by the driver' "$log")
    compiled=$(grep -c 'kernel program compiled' "$log")
    render 2> "$log.again" > /dev/null
    if [ $rc -eq 0 ] && [ "$rejected" -eq 1 ] && [ "$compiled" -eq 1 ] &&
        grep -q 'loaded from the binary cache' "$log.again"; then
        ok "cache entry $kind: $(grep -o 'rejected ([^)]*)' "$log"), one rebuild, entry valid again"
    else
        fail "cache entry $kind: rc=$rc, rejected $rejected times, compiled $compiled times"
        sed 's/^/    /' "$log" | head
    fi
done

# ---- concurrent writers of one entry -----------------------------------------
export SGRT_CACHE_DIR="$WORK/cache-concurrent"
rm -rf "$SGRT_CACHE_DIR"
pids=()
for i in 1 2 3 4; do
    "$SGRT" render --builtin cornell --accel lsg $SIZE -o "$WORK/conc$i.exr" 2> "$WORK/conc$i.txt" &
    pids+=($!)
done
crc=0
for p in "${pids[@]}"; do wait "$p" || crc=1; done
n_entries=$(ls "$SGRT_CACHE_DIR" | grep -c '\.bin$')
n_tmp=$(ls "$SGRT_CACHE_DIR" | grep -c 'tmp')
"$SGRT" render --builtin cornell --accel lsg $SIZE -o "$WORK/conc.exr" --verbose 2> "$WORK/conc.txt" > /dev/null
if [ $crc -eq 0 ] && [ "$n_entries" -eq 1 ] && [ "$n_tmp" -eq 0 ] && grep -q 'loaded from the binary cache' "$WORK/conc.txt"; then
    ok "4 concurrent writers: all succeeded, one valid entry"
else
    fail "concurrent writers: exit $crc, $n_entries entries, $n_tmp temporaries"
fi

# ---- cache directory that cannot be created or written -----------------------
echo "a regular file" > "$WORK/not-a-dir"
for dir in "$WORK/not-a-dir/cache" /proc/sgrt-cache-test; do
    if SGRT_CACHE_DIR=$dir "$SGRT" render --builtin cornell --accel sg $SIZE -o "$WORK/nd.exr" 2> "$WORK/nd.txt" >/dev/null &&
        [ -s "$WORK/nd.exr" ]; then
        ok "cache directory $dir cannot be created: render succeeded"
    else
        fail "cache directory $dir cannot be created"
        sed 's/^/    /' "$WORK/nd.txt" | head
    fi
done
# a directory that exists and cannot be written: mode 0555 (or, as root,
# whom the mode does not stop, sysfs, where no one creates files)
ro="$WORK/read-only-cache"
mkdir -p "$ro"
chmod 0555 "$ro"
[ "$(id -u)" -eq 0 ] && ro=/sys/kernel
SGRT_CACHE_DIR=$ro "$SGRT" render --builtin cornell --accel sg $SIZE -o "$WORK/lim.exr" --verbose \
    2> "$WORK/lim.txt" > /dev/null
rc=$?
if [ $rc -eq 0 ] && [ -s "$WORK/lim.exr" ] && grep -q 'not written' "$WORK/lim.txt"; then
    ok "cache directory $ro cannot be written: render succeeded, '$(grep -o 'not written: .*' "$WORK/lim.txt" | sed 's/.*: //')'"
else
    fail "cache directory $ro cannot be written: rc=$rc"
    sed 's/^/    /' "$WORK/lim.txt" | head
fi
chmod 0755 "$WORK/read-only-cache"
export SGRT_CACHE_DIR="$WORK/cache"

# ---- output directory removed during a render --------------------------------
mkdir -p "$WORK/vanish"
"$SGRT" render --builtin cornell --accel bvh --width 64 --height 48 --mode pathtrace --spp 400 --pass-spp 50 \
    -o "$WORK/vanish/v.exr" 2> "$WORK/vanish.txt" > /dev/null &
pid=$!
sleep 0.5
rm -rf "$WORK/vanish"
timeout 300 tail --pid=$pid -f /dev/null
wait $pid
rc=$?
if [ $rc -ne 0 ] && [ $rc -lt 124 ] && grep -q '^sgrt: .*cannot write' "$WORK/vanish.txt" && [ ! -e "$WORK/vanish" ]; then
    ok "output directory removed during the render: exit $rc, '$(grep '^sgrt: ' "$WORK/vanish.txt" | head -1 | cut -c1-100)...'"
else
    fail "output directory removed during the render: exit $rc"
    sed 's/^/    /' "$WORK/vanish.txt" | head
fi

# ---- file size limit while writing each output ------------------------------
limited() { # blocks of 1 KiB, command...: run with the limit, SIGXFSZ ignored
    local blocks=$1
    shift
    (trap '' XFSZ; ulimit -f "$blocks"; "$@")
}
check_limited() { # name output blocks command... ($ALSO: other outputs that must stay as they were)
    local name=$1 out=$2 blocks=$3
    shift 3
    "$@" > /dev/null 2>&1 # once without the limit: its kernels in the cache
    local f
    for f in $out ${ALSO:-}; do cp "$sentinel" "$f"; done
    limited "$blocks" "$@" > /dev/null 2> "$WORK/limit-$name.txt"
    local rc=$?
    local left also=ok
    for f in ${ALSO:-}; do cmp -s "$f" "$sentinel" || also="$f changed"; done
    [ "$also" = ok ] || fail "file size limit on the $name: $also"
    left=$(ls "$(dirname "$out")" | grep -cE '\.tmp-|\.stage-')
    if [ $rc -ne 0 ] && [ $rc -lt 124 ] && cmp -s "$out" "$sentinel" && [ "$left" -eq 0 ] &&
        grep -q '^sgrt: ' "$WORK/limit-$name.txt"; then
        ok "file size limit on the $name: exit $rc, '$(grep '^sgrt: ' "$WORK/limit-$name.txt" | head -1 | cut -c1-110)...'"
    else
        fail "file size limit on the $name: exit $rc, previous file $(cmp -s "$out" "$sentinel" && echo intact || echo changed), $left temporaries"
        sed 's/^/    /' "$WORK/limit-$name.txt" | head
    fi
}
mkdir -p "$WORK/lim"
ALSO="$WORK/lim/a.png" check_limited EXR "$WORK/lim/a.exr" 16 \
    "$SGRT" render --builtin cornell --accel bvh --width 128 --height 96 --mode pathtrace --spp 1 -o "$WORK/lim/a.exr"
perl -e 'my @r; for my $i (0..4095) { my ($a,$b)=($i*0.7, $i*0.31);
    push @r, 278,274,280,0, cos($a)*sin($b+0.1), sin($a)*sin($b+0.1), cos($b+0.1), 1e30 }
    print pack("a8 V V", "SGRAYS1", 4096, 0), pack("f<*", @r)' > "$WORK/many.rays"
check_limited hits "$WORK/lim/t.hits" 16 \
    "$SGRT" trace --builtin cornell --accel sg --rays "$WORK/many.rays" --hits "$WORK/lim/t.hits"
check_limited JSON "$WORK/lim/b.json" 1 \
    "$SGRT" bench --builtin cornell --accel lsg,bvh --mode primary $SIZE --warmup 0 --runs 1 --builds 1 --check 16 \
    --json "$WORK/lim/b.json"
"$SGRT" render --builtin cornell --accel bvh $SIZE --mode pathtrace --spp 2 -o "$WORK/ref.exr" 2>/dev/null
ALSO="$WORK/lim/p.exr $WORK/lim/p.png" check_limited "error log" "$WORK/lim/p.csv" 2 \
    "$SGRT" render --builtin cornell --accel bvh $SIZE --mode pathtrace --spp 64 --pass-spp 1 \
    --reference "$WORK/ref.exr" --error-log "$WORK/lim/p.csv" -o "$WORK/lim/p.exr"

echo "$fails failure(s)"
[ $fails -eq 0 ]

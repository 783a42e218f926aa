#!/usr/bin/env bash
# scripts/arch-check.sh SGRT OUT.txt — a fingerprint of everything a
# refactoring must leave unchanged: for every device structure on the
# built-in Cornell box and on head (../shared/scenes), the `sgrt info`
# figures (times removed), the raycast image's checksum, the single-ray and
# packet counters and figures of `sgrt bench --stats` (times removed), and
# a path-traced image's checksum. Compare two fingerprints with diff:
#   scripts/arch-check.sh build/sgrt /tmp/before.txt   # on the old tree
#   scripts/arch-check.sh build/sgrt /tmp/after.txt    # on the new one
#   diff /tmp/before.txt /tmp/after.txt
set -euo pipefail
sgrt=$(realpath "$1")
out=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
head_mesh="$root/../shared/scenes/head/head.obj.gz"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$out"
scenes=("--builtin cornell")
[ -f "$head_mesh" ] && scenes+=("$head_mesh")
for scene in "${scenes[@]}"; do
  for accel in brute sg sg-sah lsg lsg-sah bvh kd sg-sah-b ilsg ilsg-q; do
    tag="$(basename "${scene##* }") $accel"
    # shellcheck disable=SC2086
    "$sgrt" info $scene --accel "$accel" | grep -v -E 'time|^scene ' | sed "s|^|$tag info: |" >> "$out"
    # shellcheck disable=SC2086
    "$sgrt" render $scene --accel "$accel" --width 96 --height 72 -o "$tmp/r.exr" > /dev/null
    echo "$tag raycast $(md5sum < "$tmp/r.exr" | cut -c1-32)" >> "$out"
    # shellcheck disable=SC2086
    "$sgrt" bench $scene --accel "$accel" --mode primary,diffuse --width 64 --height 48 --stats \
      --runs 1 --warmup 0 --builds 1 --json "$tmp/b.json" > /dev/null
    python3 - "$tmp/b.json" "$tag" >> "$out" <<'PY'
import json, sys
drop = {"date", "device", "kernel_from_cache", "kernel_build_s", "mrays_per_s", "build_options"}
for r in json.load(open(sys.argv[1])):
    keep = {k: v for k, v in r.items() if k not in drop and not k.startswith(("kernel_s", "build_s"))}
    print(sys.argv[2], "bench:", json.dumps(keep, sort_keys=True))
PY
  done
done
for accel in bvh sg-sah lsg-sah kd; do
  "$sgrt" render --builtin cornell --accel "$accel" --mode pathtrace --spp 4 --width 48 --height 48 \
    -o "$tmp/p.exr" > /dev/null 2>&1
  echo "cornell $accel pathtrace $(md5sum < "$tmp/p.exr" | cut -c1-32)" >> "$out"
done
echo "arch-check: $(wc -l < "$out") lines in $out"

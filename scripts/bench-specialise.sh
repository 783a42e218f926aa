#!/usr/bin/env bash
# scripts/bench-specialise.sh — what "leave out what the scene does not need"
# saves (issue 9): for every scene of ../shared/scenes and every structure,
# kernel build time cold (no sgrt cache, PoCL's cache off) and cached, bytes
# uploaded, and traversal/raycast time, specialised against --generic (every
# shading feature and buffer, stack sized for the deepest possible tree).
# Writes docs/specialisation.md; raw records in out/specialise/.
#   scripts/bench-specialise.sh [--quick]    (--quick: 256x192, head and sibenik only)
set -euo pipefail
quick=0
if [ "${1:-}" = "--quick" ]; then quick=1; shift; fi
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
sgrt_build --target sgrt_cli
sgrt="$SGRT_BUILD_DIR/sgrt"
out="$SGRT_ROOT/out/specialise"
rm -rf "$out"; mkdir -p "$out"
accels=$("$sgrt" info --accels | grep -v -e '^brute$' -e '^embree$' | paste -sd, -)
scenes=(head crytek-sponza dabrovic-sponza sibenik stanford-dragon)
size=()
if [ "$quick" = 1 ]; then scenes=(head sibenik); size=(--width 256 --height 192); fi
for scene in "${scenes[@]}"; do
    for variant in specialised generic; do
        flag=(); [ "$variant" = generic ] && flag=(--generic)
        cache="$out/cache-$scene-$variant"
        # Cold: an empty sgrt cache and PoCL's own kernel cache disabled.
        SGRT_CACHE_DIR="$cache" POCL_KERNEL_CACHE=0 "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$accels" \
            --mode raycast,primary --runs 1 --warmup 0 --builds 1 --check 0 "${size[@]}" "${flag[@]}" \
            --json "$out/$scene-$variant-cold.json" > /dev/null
        # Cached (a new process: sgrt's disk cache) and timed.
        SGRT_CACHE_DIR="$cache" "$sgrt" bench "$SGRT_ROOT/scenes/$scene.json" --accel "$accels" \
            --mode raycast,primary --runs 5 --warmup 1 --builds 1 --check 64 "${size[@]}" "${flag[@]}" \
            --json "$out/$scene-$variant.json" | tee "$out/$scene-$variant.txt"
    done
done
/usr/bin/python3 - "$out" "$SGRT_ROOT/docs/specialisation.md" <<'PY'
import json, os, sys
out, dst = sys.argv[1], sys.argv[2]
rows = []
def load(p):
    return json.load(open(p)) if os.path.exists(p) else []
for f in sorted(os.listdir(out)):
    if f.endswith("-specialised.json"):
        scene = f[:-len("-specialised.json")]
        spec, gen = load(os.path.join(out, f)), load(os.path.join(out, scene + "-generic.json"))
        specc, genc = load(os.path.join(out, scene + "-specialised-cold.json")), load(os.path.join(out, scene + "-generic-cold.json"))
        def find(rs, a, m, k):
            for r in rs:
                if r["accel"] == a and r["mode"] == m and r["kernel"] == k:
                    return r
        for r in spec:
            g, sc, gc = (find(x, r["accel"], r["mode"], r["kernel"]) for x in (gen, specc, genc))
            if not g or "kernel_s_median" not in r or "kernel_s_median" not in g:
                continue
            rows.append((scene, r["accel"], r["mode"], r["kernel"], sc["kernel_build_s"] if sc else None,
                         gc["kernel_build_s"] if gc else None, r["kernel_build_s"], g["kernel_build_s"],
                         r["uploaded_bytes"], g["uploaded_bytes"], r["kernel_s_median"], g["kernel_s_median"]))
def f(x, d=3):
    return "n/m" if x is None else f"{x:.{d}f}"
with open(dst, "w") as o:
    o.write("# Specialisation: what leaving features out saves (issue 9)\n\n")
    o.write("Written by `scripts/bench-specialise.sh`. *spec* = options derived from the scene (features.h guards, "
            "stack sized from the tree, buffers only for what is read); *gen* = `--generic` (materials, lights, "
            "emitters, mirrors compiled in and their buffers uploaded; stack for depth 64). Kernel build cold = "
            "empty sgrt cache and `POCL_KERNEL_CACHE=0`; cached = sgrt's binary cache in a new process. "
            "Times are medians of 5 runs after a warm-up, device time.\n\n")
    o.write("| scene | accel | mode | kernel | build cold spec / gen (s) | build cached spec / gen (s) | uploaded spec / gen (B) | time spec / gen (ms) | gen/spec |\n")
    o.write("|---|---|---|---|---|---|---|---|---|\n")
    for s, a, m, k, c1, c2, b1, b2, u1, u2, t1, t2 in rows:
        o.write(f"| {s} | {a} | {m} | {k} | {f(c1)} / {f(c2)} | {f(b1, 4)} / {f(b2, 4)} | {u1:,} / {u2:,} | "
                f"{t1 * 1e3:.3f} / {t2 * 1e3:.3f} | {t2 / t1:.3f} |\n")
print("bench-specialise: wrote", dst)
PY

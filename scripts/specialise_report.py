#!/usr/bin/env python3
"""scripts/specialise_report.py OUT DST — the tables of scripts/bench-specialise.sh
(leave out what the scene does not need): per scene, structure, mode and kernel, specialised against
--generic: kernel build cold and cached, bytes uploaded, device time; then a
summary of what each left-out feature saves. Reads OUT/<scene>-{specialised,
generic}[-cold].json (sgrt bench --json records); writes DST (markdown)."""
import json
import os
import re
import statistics
import sys

FEATURES = [(0, "any-hit"), (1, "materials"), (2, "point lights"), (3, "emitters"), (4, "statistics"),
            (5, "mirrors"), (6, "LSG inner primitives")]


def load(p):
    return json.load(open(p)) if os.path.exists(p) else []


def features(opts):
    m = re.search(r"-DSGRT_FEATURES=0x([0-9a-f]+)u", opts or "")
    return int(m.group(1), 16) if m else None


def stack(opts):
    m = re.search(r"-DSGRT_STACK_SIZE=(\d+)", opts or "")
    return int(m.group(1)) if m else None


def names(mask):
    return ", ".join(n for b, n in FEATURES if mask is not None and mask >> b & 1) or "none"


def f(x, d=3):
    return "n/m" if x is None else f"{x:.{d}f}"


def main():
    out, dst = sys.argv[1], sys.argv[2]
    rows = []
    scenes = []
    for fn in sorted(os.listdir(out)):
        if not fn.endswith("-specialised.json"):
            continue
        scene = fn[:-len("-specialised.json")]
        scenes.append(scene)
        spec, gen = load(os.path.join(out, fn)), load(os.path.join(out, scene + "-generic.json"))
        specc = load(os.path.join(out, scene + "-specialised-cold.json"))
        genc = load(os.path.join(out, scene + "-generic-cold.json"))

        def find(rs, a, m, k):
            for r in rs:
                if r["accel"] == a and r["mode"] == m and r["kernel"] == k:
                    return r
            return None

        for r in spec:
            g, sc, gc = (find(x, r["accel"], r["mode"], r["kernel"]) for x in (gen, specc, genc))
            if not g or "kernel_s_median" not in r or "kernel_s_median" not in g:
                continue
            rows.append(dict(scene=scene, accel=r["accel"], mode=r["mode"], kernel=r["kernel"],
                             cold_s=sc["kernel_build_s"] if sc else None, cold_g=gc["kernel_build_s"] if gc else None,
                             cold_src_s=sc.get("kernel_from_cache") if sc else None,
                             cold_src_g=gc.get("kernel_from_cache") if gc else None,
                             cached_s=r["kernel_build_s"], cached_g=g["kernel_build_s"],
                             up_s=r["uploaded_bytes"], up_g=g["uploaded_bytes"],
                             t_s=r["kernel_s_median"], t_g=g["kernel_s_median"],
                             feat_s=features(r.get("build_options")), feat_g=features(g.get("build_options")),
                             stack_s=stack(r.get("build_options")), stack_g=stack(g.get("build_options")),
                             date=r.get("date"), device=r.get("device")))
    o = []
    o.append("# Specialisation: what leaving features out saves\n")
    o.append("Written by `scripts/bench-specialise.sh` (do not edit by hand). *spec* = options derived from the "
             "scene, structure and mode (`kernels/features.h` guards, stack sized from the tree, buffers only for "
             "what is read); *gen* = `--generic` (materials, point lights, emitters and mirrors compiled in and "
             "their buffers uploaded, stack for depth 64). Kernel build cold = empty sgrt cache and "
             "`POCL_KERNEL_CACHE=0`; cached = sgrt's binary cache in a new process. Times are medians of 5 runs "
             "after a warm-up, device time; 1024x768 rays unless the run was `--quick`.\n")
    if rows:
        o.append(f"**Run**: {rows[0]['date']}, device {rows[0]['device']}.\n")
    o.append("A cold build of 0.001 s or less is a kernel of a program already built in that process: the "
             "packet kernel lives in the same program as the single-ray one, and with `--generic` the raycast "
             "kernel shares the one program of every feature.\n")
    # Summary: what each left-out feature saves.
    o.append("## Summary\n")
    o.append("| scene | features left out (spec / gen, raycast) | stack entries spec / gen (range over structures; gen = max(tree, 64)) | uploaded less, trace kernels | uploaded less, raycast | cold build, first program: spec / gen (median over structures) |")
    o.append("|---|---|---|---|---|---|")
    for sc in scenes:
        rs = [r for r in rows if r["scene"] == sc]
        ray = [r for r in rs if r["mode"] == "raycast"]
        tr = [r for r in rs if r["mode"] == "primary" and r["kernel"] == "single"]
        if not ray or not tr:
            continue
        fs, fg = ray[0]["feat_s"], ray[0]["feat_g"]
        left = names(fg & ~fs) if fs is not None and fg is not None else "n/m"
        stacks = (f"{min(r['stack_s'] for r in rs)}-{max(r['stack_s'] for r in rs)} / "
                  f"{min(r['stack_g'] for r in rs)}-{max(r['stack_g'] for r in rs)}")
        dt = sorted({r["up_g"] - r["up_s"] for r in tr})
        dr = sorted({r["up_g"] - r["up_s"] for r in ray})
        cs = [r["cold_s"] for r in tr if r["cold_s"] is not None]
        cg = [r["cold_g"] for r in tr if r["cold_g"] is not None]
        o.append(f"| {sc} | {left} (spec raycast: {names(fs)}) | {stacks} | "
                 f"{', '.join(f'{d:,} B' for d in dt)} | {', '.join(f'{d:,} B' for d in dr)} | "
                 f"{f(statistics.median(cs)) if cs else 'n/m'} / {f(statistics.median(cg)) if cg else 'n/m'} s |")
    o.append("")
    o.append("Device time, generic / specialised (median and range over scenes and structures; > 1: the "
             "specialised kernel is faster):\n")
    o.append("| mode | kernel | median | min | max | pairs |")
    o.append("|---|---|---|---|---|---|")
    for mode, kernel in (("primary", "single"), ("primary", "packet"), ("raycast", "render")):
        q = [r["t_g"] / r["t_s"] for r in rows if r["mode"] == mode and r["kernel"] == kernel and r["t_s"] > 0]
        if q:
            o.append(f"| {mode} | {kernel} | {statistics.median(q):.3f} | {min(q):.3f} | {max(q):.3f} | {len(q)} |")
    o.append("")
    o.append("## Every configuration\n")
    o.append("| scene | accel | mode | kernel | build cold spec / gen (s) | build cached spec / gen (s) | uploaded spec / gen (B) | time spec / gen (ms) | gen/spec |")
    o.append("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        o.append(f"| {r['scene']} | {r['accel']} | {r['mode']} | {r['kernel']} | {f(r['cold_s'])} / {f(r['cold_g'])} | "
                 f"{f(r['cached_s'], 4)} / {f(r['cached_g'], 4)} | {r['up_s']:,} / {r['up_g']:,} | "
                 f"{r['t_s'] * 1e3:.3f} / {r['t_g'] * 1e3:.3f} | {r['t_g'] / r['t_s']:.3f} |")
    with open(dst, "w") as fh:
        fh.write("\n".join(o) + "\n")
    print("bench-specialise: wrote", dst)


if __name__ == "__main__":
    main()

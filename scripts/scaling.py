#!/usr/bin/env python3
"""scripts/scaling.py OUT DOCS SCENE ELAPSED QUICK — tables and plots of
scripts/bench-scaling.sh: construction time, memory and per-ray time against
the triangle count, per structure, with the growth exponent of each cost
(least-squares slope of log(cost) against log(triangles) over the levels).
Reads OUT/*.json (sgrt bench --json records); writes DOCS/scaling.md,
DOCS/scaling.json and DOCS/plots/scaling-*.png (without matplotlib: no plots).
"""
import glob
import json
import math
import os
import sys

ORDER = ["sg", "sg-sah", "lsg", "lsg-sah", "bvh", "kd", "embree"]


def slope(xs, ys):
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x and y and x > 0 and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx else None


def fmt(v, digits=4):
    if v is None:
        return "n/m"
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"


def main():
    out, docs, scene, elapsed, quick = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5] == "1"
    records = []
    for p in sorted(glob.glob(os.path.join(out, "*.json"))):
        with open(p) as f:
            records.extend(json.load(f))
    if not records:
        sys.exit("scaling.py: no records in " + out)
    tris = sorted({r["triangles"] for r in records})
    accels = [a for a in ORDER if any(r["accel"] == a for r in records)]
    ok = [r for r in records if r.get("verdict") == "ok"]

    def rec(a, n, mode, kernel):
        for r in ok:
            if r["accel"] == a and r["triangles"] == n and r["mode"] == mode and r["kernel"] == kernel:
                return r
        return None

    def any_rec(a, n):
        for r in records:
            if r["accel"] == a and r["triangles"] == n:
                return r
        return None

    def build(a, n):
        r = any_rec(a, n)
        return r["build_s_median"] if r else None

    def mem(a, n):
        r = any_rec(a, n)
        return r["mem_bytes"] if r else None

    def ns_per_ray(a, n, mode, kernel):
        r = rec(a, n, mode, kernel)
        return r["kernel_s_median"] / r["rays"] * 1e9 if r and r["rays"] else None

    def params_of(a):
        if a == "embree":
            return "embree: its own BVH builder (robust flag, medium build quality)"
        p = (any_rec(a, tris[0]) or {}).get("params", {})
        return "%s %s" % (a, " ".join("%s=%s" % (k, v) for k, v in p.items() if k in ("res", "depth", "leaf", "big") and v))

    packet = lambda a: "packet16" if a == "embree" else "packet"
    figures = [
        ("construction time (s)", lambda a, n: build(a, n)),
        ("memory (MiB: nodes + indices + planes, triangles excluded; LSG and BVH have no index buffer)",
         lambda a, n: mem(a, n) / 2 ** 20 if mem(a, n) is not None else None),
        ("memory per triangle (B)", lambda a, n: mem(a, n) / n if mem(a, n) is not None else None),
        ("primary rays, single-ray kernel (ns per ray)", lambda a, n: ns_per_ray(a, n, "primary", "single")),
        ("primary rays, packet kernel (ns per ray; Embree: 16-ray packets)",
         lambda a, n: ns_per_ray(a, n, "primary", packet(a))),
        ("diffuse rays, single-ray kernel (ns per ray)", lambda a, n: ns_per_ray(a, n, "diffuse", "single")),
    ]
    r0 = records[0]
    lines = [
        "# Scaling: costs against the triangle count",
        "",
        "Written by `scripts/bench-scaling.sh%s` (do not edit by hand). The %s scene subdivided at load time "
        "(`--subdivide N`: every triangle into N*N), one `sgrt bench` run per level; every structure's hits "
        "were checked against the double-precision brute-force oracle on 64 rays of each set before timing "
        "(a structure that fails gets no figure)." % (" --quick" if quick else "", scene),
        "",
        "**Device**: %s. **Rays**: %ux%u, primary = the scene camera's rays, diffuse = cosine-weighted "
        "rays from the primary hits (docs/design.md §6). Per-ray time = median device time of the kernel over "
        "the runs after a warm-up, divided by the rays (Embree: host wall time with the same threads). "
        "Construction = median of the builds (3 builds below 7.8M triangles, 1 at 7.8M), host threads: all "
        "cores. **Run**: %s, %d s in all. The machine is a shared 2-core VM: absolute times are noisy; "
        "compare within a column." % (r0["device"], r0["width"], r0["height"], r0["date"], elapsed),
        "",
        "Parameters (every level the same): " + "; ".join(params_of(a) for a in accels) + ".",
        "",
    ]
    growth = {}
    for title, fn in figures:
        lines += ["## " + title, "", "| triangles | " + " | ".join(a.upper() for a in accels) + " |",
                  "|---|" + "---|" * len(accels)]
        for n in tris:
            lines.append("| {:,} | ".format(n) + " | ".join(fmt(fn(a, n)) for a in accels) + " |")
        row = []
        for a in accels:
            s = slope(tris, [fn(a, n) for n in tris])
            growth[(title, a)] = s
            row.append(fmt(s, 3))
        lines += ["| growth exponent | " + " | ".join(row) + " |", ""]
    lines += [
        "Growth exponent = least-squares slope of log(figure) against log(triangles) over the levels: "
        "1 = linear in the triangle count, 0 = independent of it. For per-ray times a slope near 0 is "
        "the logarithmic behaviour expected of a good hierarchy; memory per triangle has the exponent of "
        "memory minus 1.",
        "",
        "Plots: `docs/plots/scaling-build.png`, `scaling-memory.png`, `scaling-rays.png` (log-log).",
        "",
    ]
    os.makedirs(os.path.join(docs, "plots"), exist_ok=True)
    with open(os.path.join(docs, "scaling.md"), "w") as f:
        f.write("\n".join(lines))
    with open(os.path.join(docs, "scaling.json"), "w") as f:
        json.dump(records, f, indent=1)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("scaling.py: no matplotlib, no plots", file=sys.stderr)
        return
    plots = [("scaling-build.png", [figures[0]]), ("scaling-memory.png", [figures[1]]),
             ("scaling-rays.png", [figures[3], figures[5]])]
    for name, figs in plots:
        fig, axes = plt.subplots(1, len(figs), figsize=(6 * len(figs), 4.5), squeeze=False)
        for ax, (title, fn) in zip(axes[0], figs):
            for a in accels:
                pts = [(n, fn(a, n)) for n in tris if fn(a, n)]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=a)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("triangles")
            ax.set_title(title, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle("%s subdivided: %s" % (scene, r0["device"][:60]), fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "plots", name), dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    main()

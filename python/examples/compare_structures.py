#!/usr/bin/env python3
"""Compare every structure of sgrt on one scene: build time, memory, and
primary-ray time; plot time against memory with matplotlib.

    python compare_structures.py                      # the built-in teapot-in-stadium
    python compare_structures.py ../../scenes/sibenik.json --width 512 --height 384 -o sibenik.png
"""
import argparse
import statistics
import time

import sgrt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?", default="builtin:teapot-in-stadium",
                    help="scene file, mesh, or builtin:NAME (default builtin:teapot-in-stadium)")
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--height", type=int, default=512)
    ap.add_argument("--runs", type=int, default=5, help="timed traces per structure (median)")
    ap.add_argument("--accels", default=",".join(a for a in sgrt.accels() if a != "brute"),
                    help="comma-separated (default: every structure but brute)")
    ap.add_argument("--device", default=None)
    ap.add_argument("-o", "--output", default="structures.png", help="plot (PNG)")
    args = ap.parse_args()

    if args.scene.startswith("builtin:"):
        scene = sgrt.Scene.builtin(args.scene[len("builtin:"):])
    else:
        scene = sgrt.Scene.load(args.scene)
    origins, directions = scene.camera_rays(args.width, args.height)
    rays = sgrt.pack_rays(origins, directions)
    tris = scene.info()["triangles"]
    print("# %s: %d triangles, %d primary rays, device %s" % (args.scene, tris, len(rays),
                                                               sgrt.Context(args.device).device))
    print("%-8s %9s %12s %8s %11s %11s %9s" % ("accel", "build_s", "mem_bytes", "B/tri", "kernel_ms", "wall_ms",
                                               "Mrays/s"))
    rows = []
    for name in args.accels.split(","):
        accel = sgrt.Accel(scene, name, device=args.device)
        info = accel.info()
        accel.trace(rays=rays)  # uploads and builds the kernel once
        kernel, wall = [], []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            h = accel.trace(rays=rays)
            wall.append(time.perf_counter() - t0)
            kernel.append(h.kernel_seconds)
        # Embree traces on the host: no device time, its wall time counts.
        k = statistics.median(kernel) if max(kernel) > 0 else statistics.median(wall)
        w = statistics.median(wall)
        mem = info["memory_bytes"]
        rows.append((name, info["build_seconds"], mem, k))
        print("%-8s %9.4f %12d %8.2f %11.3f %11.3f %9.3f" % (name, info["build_seconds"], mem, mem / max(tris, 1),
                                                             k * 1e3, w * 1e3, len(rays) / k / 1e6))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (pip install matplotlib): no plot")
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, _, mem, k in rows:
        ax.scatter(mem / max(tris, 1), k * 1e3)
        ax.annotate(name, (mem / max(tris, 1), k * 1e3), textcoords="offset points", xytext=(4, 4))
    ax.set_xlabel("structure memory (bytes per triangle)")
    ax.set_ylabel("primary rays: kernel time (ms)")
    ax.set_title("%s, %d rays" % (args.scene, len(rays)))
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)
    print("wrote %s" % args.output)


if __name__ == "__main__":
    main()

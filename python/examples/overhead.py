#!/usr/bin/env python3
"""Python overhead of Accel.trace against `sgrt bench` on the same rays.

Makes N primary rays of a scene's camera with numpy, writes them as a .rays
file, times `sgrt bench SCENE --rays FILE --accel A --kernel single` (device
time of the kernel, median of its runs), then times accel.trace(origins,
directions) from numpy (wall time of the whole call: packing, upload, kernel,
read-back, the arrays returned; median of as many runs) on the same device.
The two alternate for --rounds rounds (a loaded machine drifts): bench's
figure is the median of its rounds' medians, the package's the median of
all its runs.

    python overhead.py --cli build/sgrt [--scene builtin:cornell] [--rays 1000000] [--accel bvh]
"""
import argparse
import json
import os
import re
import statistics
import struct
import subprocess
import tempfile
import time

import numpy as np

import sgrt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", required=True, help="the sgrt command (build/sgrt)")
    ap.add_argument("--scene", default="builtin:cornell")
    ap.add_argument("--rays", type=int, default=1000000)
    ap.add_argument("--accel", default="bvh")
    ap.add_argument("--runs", type=int, default=9, help="timed runs per round and side")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--device", default=None)
    args = ap.parse_args()

    if args.scene.startswith("builtin:"):
        scene = sgrt.Scene.builtin(args.scene[len("builtin:"):])
        scene_arg = ["--builtin", args.scene[len("builtin:"):]]
    else:
        scene = sgrt.Scene.load(args.scene)
        scene_arg = [args.scene]
    side = int(round(args.rays ** 0.5))
    origins, directions = scene.camera_rays(side, args.rays // side)
    n = len(origins)
    rays = sgrt.pack_rays(origins, directions)
    dev = ["--device", str(args.device)] if args.device is not None else []
    accel = sgrt.Accel(scene, args.accel, device=args.device)
    accel.trace(origins, directions)  # warm-up: upload and kernel build, as bench's
    bench, wall, kernel, wall_packed = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "primary.rays")
        with open(path, "wb") as f:
            f.write(b"SGRAYS1\0" + struct.pack("<II", n, 0) + rays.tobytes())
        for _ in range(args.rounds):
            with tempfile.NamedTemporaryFile(suffix=".json", dir=tmp) as js:
                out = subprocess.run([args.cli, "bench"] + scene_arg + dev + [
                    "--rays", path, "--accel", args.accel, "--kernel", "single", "--runs", str(args.runs),
                    "--warmup", "1", "--builds", "1", "--check", "256", "--json", js.name],
                    check=True, capture_output=True, text=True).stdout
                rec = [r for r in json.load(open(js.name)) if r.get("kernel", "single") == "single"][0]
            bench.append(rec["kernel_s_median"] * 1e3)
            for _ in range(args.runs):
                t0 = time.perf_counter()
                h = accel.trace(origins, directions)
                wall.append(time.perf_counter() - t0)
                kernel.append(h.kernel_seconds)
                t0 = time.perf_counter()
                accel.trace(rays=rays)
                wall_packed.append(time.perf_counter() - t0)
    device = re.search(r"^# device (.*)$", out, re.M).group(1)
    bench_ms = statistics.median(bench)
    w = statistics.median(wall) * 1e3
    k = statistics.median(kernel) * 1e3
    wp = statistics.median(wall_packed) * 1e3
    print("device            %s" % device)
    print("python device     %s" % accel.context.device)
    print("scene             %s, %d triangles, %d rays, accel %s, %d rounds of %d runs" % (
        args.scene, scene.info()["triangles"], n, args.accel, args.rounds, args.runs))
    print("sgrt bench        kernel median of %d rounds' medians %.3f ms (rounds' min %.3f, max %.3f)" % (
        len(bench), bench_ms, min(bench), max(bench)))
    print("python trace      wall median %.3f ms (min %.3f, max %.3f); its kernel median %.3f ms" % (
        w, min(wall) * 1e3, max(wall) * 1e3, k))
    print("python rays=      wall median %.3f ms (pre-packed rays)" % wp)
    print("overhead          %.1f %% over sgrt bench's kernel time, %.1f %% over the call's own kernel time" % (
        100.0 * (w / bench_ms - 1.0), 100.0 * (w / k - 1.0)))


if __name__ == "__main__":
    main()
